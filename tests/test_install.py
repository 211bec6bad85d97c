"""The README's first command as a new user runs it: a regular (not editable) install into a
fresh virtual environment, then ``corral sim`` from a folder outside the clone."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pytest

from tests.files import ROOT

LEFT_OUT = shutil.ignore_patterns(".git", "build", "*.egg-info", "runs", "out", "__pycache__",
                                  ".pytest_cache", ".ruff_cache", ".hypothesis")


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> Path:
    """A fresh venv holding ``pip install .`` of a copy of this checkout; its bin folder."""
    base = tmp_path_factory.mktemp("install")
    source = base / "clone"
    shutil.copytree(ROOT, source, ignore=LEFT_OUT)
    env_dir = base / "venv"
    venv.create(env_dir, with_pip=True)
    bin_dir = env_dir / "bin"
    proc = subprocess.run([str(bin_dir / "python"), "-m", "pip", "install", "-q",
                           "--disable-pip-version-check", str(source)],
                          capture_output=True, text=True, timeout=1200)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return bin_dir


def _site_packages(bin_dir: Path) -> Path:
    out = subprocess.run([str(bin_dir / "python"), "-c",
                          "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                         capture_output=True, text=True, check=True)
    return Path(out.stdout.strip())


def test_the_install_adds_one_top_level_import_package_corral(installed):
    site = _site_packages(installed)
    record = next(site.glob("corral-*.dist-info")) / "RECORD"
    tops = set()
    for line in record.read_text().splitlines():
        path = Path(line.split(",")[0])
        if path.parts[0].endswith(".dist-info") or path.parts[0] == "..":
            continue  # the metadata, and the console script in bin/
        tops.add(path.parts[0].removesuffix(".py"))
    assert tops == {"corral"}
    assert (site / "corral" / "behaviours" / "algorithms" / "order.py").exists()
    assert (site / "corral" / "config" / "default.yaml").exists()
    assert not any((site / name).exists() for name in ("trees", "behaviours", "config", "sim"))


def test_corral_sim_succeeds_from_a_folder_outside_the_clone(installed, tmp_path):
    proc = subprocess.run([str(installed / "corral"), "sim"], capture_output=True, text=True,
                          timeout=600, cwd=tmp_path)  # exactly as the README has it
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "SUCCESS" in proc.stdout
    summary = json.loads((tmp_path / "runs" / "seed-1" / "summary.json").read_text())
    assert summary["success"] is True and summary["blue_delivered"] == 3
    assert (tmp_path / "runs" / "seed-1" / "run.mcap").exists()
    snapshot = subprocess.run([str(installed / "python"), "-m", "corral.trees.logs.snapshot",
                               "runs/seed-1/run.mcap", "--at", "5", "--out", "moment.png"],
                              capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert snapshot.returncode == 0, snapshot.stderr[-2000:]
    assert (tmp_path / "moment.png").stat().st_size > 1000


def test_the_installed_package_does_not_reach_into_the_clone(installed, tmp_path):
    proc = subprocess.run([str(installed / "python"), "-c",
                           "import corral.trees.cli as m; print(m.__file__)"],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode == 0 and str(ROOT) not in proc.stdout
    assert sys.prefix not in proc.stdout
