"""``corral sim`` from the command line (trees/cli/sim.py): the fixed summary, its flags, one-line
errors."""

from __future__ import annotations

import json

from tests.command import corral


def test_sim_json_is_exactly_the_fixed_summary(tmp_path):
    proc = corral("sim", "--seed", "3", "--perception", "model", "--json", "--out",
                   str(tmp_path))
    s = json.loads(proc.stdout)
    assert list(s) == ["scenario", "success", "time_s", "blue_collected", "blue_delivered",
                       "red_collected", "red_touched", "wall_hits", "ticks", "planner",
                       "world", "reason", "profile", "failure", "pose", "balls",
                       "believed_held", "contacts"]  # the fixed first
    assert s["world"] == "realistic"  # the default world
    assert s["failure"] is None if s["success"] else s["reason"].startswith(
        s["failure"]["class"] + ": ")
    assert proc.returncode == (0 if s["success"] else 1)
    assert s["scenario"] == "seed-3" and s["planner"] == "optimal"
    assert isinstance(s["time_s"], float) and isinstance(s["ticks"], int)


def test_sim_without_flags_says_where_the_picture_is(tmp_path):
    proc = corral("sim", "--perception", "model", cwd=tmp_path)
    assert "picture: runs/seed-1/trajectory.png" in proc.stdout
    assert (tmp_path / "runs" / "seed-1" / "trajectory.png").is_file()


def test_sim_greedy_planner_flag(tmp_path):
    s = json.loads(corral("sim", "--seed", "3", "--perception", "model", "--planner",
                           "greedy", "--json", "--out", str(tmp_path)).stdout)
    assert s["planner"] == "greedy"


def test_sim_bad_scenario_is_one_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\n")
    proc = corral("sim", "--scenario", str(bad))
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
    assert "bad.yaml" in proc.stderr and "missing" in proc.stderr
