"""Settings: defaults, overlay, and one clear line for each kind of mistake."""

from __future__ import annotations

import dataclasses
import re
import subprocess
from pathlib import Path

import pytest
import yaml

from corral.trees.settings import SettingsError, default_path, load_settings
from tests.command import CORRAL


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "user.yaml"
    path.write_text(text)
    return path


def test_defaults_hold_field_facts(settings):
    assert settings.camera.fx == 927.0 and settings.camera.pitch_deg == 18.0
    assert (settings.myrio.host, settings.myrio.port) == ("172.16.0.1", 4000)
    b, planner = settings.behaviours, settings.planner  # the cost model follows the robot
    assert planner.turn_rate_deg_s <= b.drive.turn_full_deg_s * b.rotate.speed
    assert planner.straight_speed_mps <= b.drive.forward_full_mps * b.track.far_speed


def test_settings_are_immutable(settings):
    with pytest.raises(dataclasses.FrozenInstanceError):
        settings.camera.fx = 1.0


def test_overlay_changes_only_named_keys(tmp_path):
    s = load_settings(_write(tmp_path, "myrio:\n  port: 4100\n  frame: {turn_sign: 1}\n"))
    assert s.myrio.port == 4100 and s.myrio.frame.turn_sign == 1
    assert s.myrio.host == "172.16.0.1" and s.myrio.frame.left_sign == -1
    assert str(tmp_path / "user.yaml") in s.source


def test_every_default_has_a_comment_with_unit():
    """One place for every tunable: each leaf of default.yaml carries a comment."""
    for line in default_path().read_text().splitlines():
        if re.match(r"^\s+\w+:\s*\S", line) and not line.strip().startswith("#"):
            assert "#" in line, f"no comment: {line!r}"


def test_default_yaml_has_no_key_the_code_ignores():
    data = yaml.safe_load(default_path().read_text())
    assert isinstance(data, dict)
    load_settings()  # build() refuses unknown and missing keys alike


@pytest.mark.parametrize(("text", "message"), [
    ("camera:\n  fxx: 3\n", r"user\.yaml: camera\.fxx: unknown key \(expected one of: .*fx"),
    ("planner:\n  turn_rate_deg_s: fast\n",
     r"user\.yaml: planner\.turn_rate_deg_s: expected a number in \[0\.1, 720\.0\], got 'fast'"),
    ("planner:\n  turn_rate_deg_s: -4\n", r"planner\.turn_rate_deg_s: expected a number in"),
    ("myrio:\n  port: 4000.5\n", r"myrio\.port: expected an integer in \[0, 65535\], got 4000\.5"),
    ("planner:\n  mode: clever\n", r"planner\.mode: expected one of optimal, greedy, got 'clever'"),
    ("myrio:\n  frame:\n    turn_sign: 2\n", r"myrio\.frame\.turn_sign: expected one of -1, 1"),
    ("myrio:\n  frame:\n    lift_index: 1\n", r"myrio\.frame: expected five different indices"),
    ("camera: 3\n", r"user\.yaml: camera: expected a mapping, got 3"),
    ("camera:\n  fx: [1\n", r"user\.yaml: invalid YAML at line \d+"),
    ("- 1\n- 2\n", r"user\.yaml: expected a mapping of settings, got list"),
    ("planner:\n  small_angle_deg: true\n", r"planner\.small_angle_deg: expected a number"),
])
def test_bad_values_give_one_line(tmp_path, text, message):
    with pytest.raises(SettingsError) as info:
        load_settings(_write(tmp_path, text))
    assert re.search(message, str(info.value)), str(info.value)
    assert "\n" not in str(info.value)


def test_missing_file_is_one_line(tmp_path):
    with pytest.raises(SettingsError, match=r"nope\.yaml: cannot read"):
        load_settings(tmp_path / "nope.yaml")


def test_cli_prints_one_line_and_exits_nonzero(tmp_path):
    bad = _write(tmp_path, "myrio:\n  port: many\n")
    proc = subprocess.run([*CORRAL, "myrio-stub", "--config", str(bad)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0
    assert "myrio.port: expected an integer" in proc.stderr and "Traceback" not in proc.stderr


def test_the_old_drive_test_key_still_works_for_one_release_with_a_warning(tmp_path, capsys):
    old = tmp_path / "old.yaml"
    old.write_text("drive_test:\n  min_r2: 0.9\n")
    assert load_settings(old).calibrate_drive.min_r2 == 0.9
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "old.yaml: drive_test: renamed calibrate_drive" in err[0]
    both = tmp_path / "both.yaml"
    both.write_text("drive_test:\n  min_r2: 0.9\ncalibrate_drive:\n  min_r2: 0.8\n")
    with pytest.raises(SettingsError, match="both are given"):
        load_settings(both)
