"""``corral bench --failures DIR`` (trees/tools/failures.py): each failed run as a folder that
makes it again to the bit."""

from __future__ import annotations

import json

import yaml

from corral.trees.tools.failures import SAME_RUN
from tests.command import corral
from tests.files import SCENARIOS


def test_a_failed_run_s_folder_makes_the_same_run_again_through_corral_sim(tmp_path):
    """A run made to fail (8 s of time is too little for any mission), on a drawn robot:
    its folder's command makes it again to the bit, with the bench's own overlay."""
    arenas = tmp_path / "arenas"
    arenas.mkdir()
    (arenas / "case.yaml").write_text((SCENARIOS / "report2019.yaml").read_text())
    short = tmp_path / "short.yaml"
    short.write_text("sim:\n  time_limit_s: 8.0\n")
    bench = corral("bench", "--scenarios", str(arenas), "--world", "varied", "--config",
                   str(short), "--jobs", "1", "--failures", str(tmp_path / "failed"))
    assert bench.returncode == 0, bench.stderr
    runs = json.loads((tmp_path / "failed" / "runs.json").read_text())["optimal"]
    assert len(runs) == 1 and not runs[0]["success"]
    kind = runs[0]["failure"]["class"]
    assert f"| {kind} | 1 |" in bench.stdout and "| every failure | 1 | |" in bench.stdout
    folder = tmp_path / "failed" / f"optimal-{runs[0]['scenario']}"
    for name in ("scenario.yaml", "world.yaml", "run.mcap", "trajectory.png", "ticks.jsonl",
                 "summary.json", "postmortem.md", "failure.json"):
        assert (folder / name).is_file(), name
    world = yaml.safe_load((folder / "world.yaml").read_text())
    assert world["sim"]["worlds"]["fitted"] == runs[0]["profile"]
    assert world["sim"]["perception"] == "model" and world["planner"]["mode"] == "optimal"
    postmortem = (folder / "postmortem.md").read_text()
    assert f"**{kind}**: {runs[0]['failure']['evidence']}" in postmortem
    command = next(line for line in postmortem.splitlines() if "again, to the bit" in line)
    args = command.split("`")[1].split()
    assert args[:2] == ["corral", "sim"]
    again = corral(*args[1:], "--json")
    assert again.returncode == 1, again.stderr  # it fails again
    summary = json.loads(again.stdout)
    assert {k: summary[k] for k in SAME_RUN} == {k: runs[0][k] for k in SAME_RUN}


def test_a_bench_with_no_failure_writes_no_folder_but_its_runs(tmp_path):
    arenas = tmp_path / "arenas"
    arenas.mkdir()
    (arenas / "easy.yaml").write_text((SCENARIOS / "report2019.yaml").read_text())
    bench = corral("bench", "--scenarios", str(arenas), "--world", "ideal", "--jobs", "1",
                   "--failures", str(tmp_path / "failed"))
    assert bench.returncode == 0, bench.stderr
    assert [p.name for p in (tmp_path / "failed").iterdir()] == ["runs.json"]
    assert "failures: 0 folders" in bench.stdout
