"""The whole tree: its shape, scripted Observations through it, the runner's rules, and
whole missions in the embedded world."""

from __future__ import annotations

import dataclasses
import io
import json
import math
import multiprocessing
import os
import subprocess
from pathlib import Path

import py_trees
import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.perception.observation import Observation
from corral.sim.scenario import generate, load_scenario
from corral.transport.codec import STOP, MotionCommand
from corral.trees.mission import command_filters, create_mission_tree
from corral.trees.run.simulate import simulate
from corral.trees.runner import MissionError, Runner
from tests.behaviour_harness import balls
from tests.command import CORRAL

SCENARIOS = Path(__file__).parent / "scenarios"
SURVEY_VIEW = dict(blue=[(2.6, 0.2), (3.1, -0.6), (3.6, 0.8)], red=[(3.0, 0.1)],
                   green=[])


class Script:
    """A runner fed by the test: a clock, scripted Observations and a recording link."""

    def __init__(self, settings, **view) -> None:
        self.now, self.sent, self.healthy = 0.0, [], True
        self.view, self.stale = dict(view or SURVEY_VIEW), False
        self.frame = 0
        self.log = io.StringIO()
        self.runner = Runner(create_mission_tree(settings), clock=lambda: self.now,
                             perceive=self.perceive, send=self.sent.append,
                             link_healthy=lambda: self.healthy, log=self.log,
                             filters=command_filters(settings))

    def perceive(self) -> Observation:
        stamp = self.now - 1.0 if self.stale else self.now
        v = self.view
        self.frame += 1  # a new frame every tick
        return Observation(stamp, balls(v["blue"]), balls(v["red"]), balls(v["green"]),
                           frame=self.frame)

    def tick(self, n: int = 1) -> Status:
        for _ in range(n):
            status = self.runner.tick()
            self.now += 1 / 30
        return status

    def bb(self, key: str) -> object:
        return self.runner.watch.get(key)


def test_tree_has_the_mission_shape(settings):
    root = create_mission_tree(settings)
    text = py_trees.display.ascii_tree(root)
    for name in ("Remember red balls", "Safety guard", "Stop", "Run", "Survey, then Plan",
                 "Rotate to ball 1", "AvoidRed 1", "TrackBlue 1", "SearchBlue 1",
                 "Ball 3", "Rotate home", "AvoidRed home", "AlignToGoal", "SearchGoal",
                 "Release", "FollowRoute 1", "Progress guard home", "Every ball held"):
        assert name in text, name
    names = [n.name for n in root.iterate()]
    assert len(names) == len(set(names))  # unique: tree.json snapshots key on them


def test_survey_then_plan_then_the_first_rough_turn(settings):
    script = Script(settings)
    script.tick(settings.survey.frames + settings.confirm.frames)
    assert script.bb(K.PLAN) is not None and script.bb(K.PLAN).mode == "optimal"
    script.tick(2)
    path = json.loads(script.log.getvalue().splitlines()[-1])["running"]
    assert path[-1] in ("Rotate to ball 1", "TrackBlue 1")
    assert script.sent[-1] != STOP


def test_stale_observation_stops_everything_then_the_mission_resumes(settings):
    script = Script(settings)
    script.tick(settings.survey.frames + settings.confirm.frames + 3)
    plan = script.bb(K.PLAN)
    script.stale = True
    script.tick(5)
    assert script.sent[-5:] == [STOP] * 5
    line = json.loads(script.log.getvalue().splitlines()[-1])
    assert line["running"][-1] == "Stop"
    script.stale = False
    script.tick(2)
    assert script.bb(K.PLAN) is plan  # not planned again: resumed, not restarted
    assert script.sent[-1] != STOP


def test_link_down_stops_everything(settings):
    script = Script(settings)
    script.tick(settings.survey.frames + settings.confirm.frames + 3)
    script.healthy = False
    script.tick(3)
    assert script.sent[-3:] == [STOP] * 3


def test_no_command_written_means_stop(settings):
    """A tree whose behaviour writes nothing, after a tick that commanded motion: the
    runner's own fallback sends STOP (the mission's Survey writes STOP itself, so a whole
    mission would not show it)."""
    import py_trees

    from corral.behaviours.blackboard import COMMAND
    from corral.trees.runner import Runner

    class Quiet(py_trees.behaviour.Behaviour):
        def update(self) -> py_trees.common.Status:
            return py_trees.common.Status.RUNNING

    sent = []
    runner = Runner(Quiet("quiet"), clock=lambda: 0.0, perceive=lambda: None,
                    send=sent.append, link_healthy=lambda: True)
    runner.bb.set(COMMAND, MotionCommand(forward=0.5))  # left over from an earlier tick
    for _ in range(3):
        runner.tick()
    assert sent == [STOP, STOP, STOP]


def test_a_behaviour_that_raises_stops_the_robot_with_the_tick(settings, monkeypatch):
    script = Script(settings)
    script.tick(settings.survey.frames + settings.confirm.frames + 2)
    from corral.behaviours import track_blue

    def boom(*_args, **_kw):
        raise ZeroDivisionError("bad target")
    monkeypatch.setattr(track_blue.TrackBlue, "update", boom)
    with pytest.raises(MissionError, match=r"tick \d+: ZeroDivisionError in TrackBlue 1: "
                                           r"bad target; the robot was stopped"):
        for _ in range(200):
            script.tick()
    assert script.sent[-1] == STOP


def test_tick_log_lines(settings):
    script = Script(settings)
    script.tick(settings.survey.frames + settings.confirm.frames + 2)
    lines = [json.loads(x) for x in script.log.getvalue().splitlines()]
    assert [x["tick"] for x in lines] == list(range(len(lines)))
    last = lines[-1]
    assert set(last) == {"schema", "tick", "t", "clock", "link", "observation", "fresh",
                         "wanted", "command", "filtered", "running", "doing", "transitions",
                         "confirmed", "pose", "gains", "drift", "mission"}  # docs/contracts.md
    assert last["running"][0] == "Mission" and len(last["command"]) == 5
    assert len(last["observation"]["blue"]) == 3
    assert last["mission"]["held"] == [] and last["mission"]["missing"] == []
    assert set(last["mission"]["route"]) == {"leg", "points", "replans", "forced", "stalls",
                                             "handed"}


def test_the_logs_carry_what_is_held(settings, tmp_path):
    """A whole mission: the tick log's last line and run.mcap's /mission hold every pick-up."""
    from mcap.reader import make_reader
    result = simulate(_model(settings), generate(3), tmp_path)
    assert result.summary["success"]
    last = json.loads((tmp_path / "ticks.jsonl").read_text().splitlines()[-1])
    assert len(last["mission"]["held"]) == 3
    with open(tmp_path / "run.mcap", "rb") as f:
        held = [json.loads(m.data)["held"] for _, ch, m in make_reader(f).iter_messages()
                if ch.topic == "/mission"]
    assert held and len(held[-1]) == 3 and all(h["sure"] in (True, False) for h in held[-1])


# -- whole missions in the embedded world ---------------------------------------------------

def _model(settings):
    return dataclasses.replace(settings, sim=dataclasses.replace(settings.sim,
                                                                 perception="model"))


def test_same_seed_same_summary(settings):
    st = _model(settings)
    a, b = simulate(st, generate(4)).summary, simulate(st, generate(4)).summary
    assert a == b


def _ideal(settings):
    return dataclasses.replace(settings, sim=dataclasses.replace(settings.sim, world="ideal"))


def test_the_2019_report_layout_is_completed(settings):
    """In the ideal world: the layout of the 2019 report, rendered."""
    s = simulate(_ideal(settings), load_scenario(SCENARIOS / "report2019.yaml")).summary
    assert s["success"] and s["blue_delivered"] == 3 and s["red_touched"] == 0, s


def _tight_reds(settings, world: str, out=None) -> dict:
    st = dataclasses.replace(settings, sim=dataclasses.replace(settings.sim, world=world,
                                                               perception="render"))
    return simulate(st, load_scenario(SCENARIOS / "tight_reds.yaml"), out).summary


def test_a_run_writes_its_files(settings, tmp_path):
    s = simulate(settings, generate(1), tmp_path).summary
    for name in ("summary.json", "ticks.jsonl", "trajectory.png", "tree.json"):
        assert (tmp_path / name).is_file()
    assert json.loads((tmp_path / "summary.json").read_text()) == s


def test_the_tight_reds_layout_rendered_in_the_realistic_world(settings):
    """The known hard layout (red balls crowd every blue one), in the default world, fully
    rendered: every blue ball in without touching a red one."""
    s = _tight_reds(settings, "realistic")
    assert s["success"] and s["blue_delivered"] == 3 and s["red_touched"] == 0, s


def test_the_tight_reds_layout_rendered_in_the_ideal_world(settings):
    s = _tight_reds(settings, "ideal")
    assert s["success"] and s["red_touched"] == 0, s


def _render_run(job: tuple[int, str]) -> dict:
    seed, world = job
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {seed % max(1, os.cpu_count() or 1)})
    from corral.trees.settings import load_settings
    st = load_settings()
    st = dataclasses.replace(st, sim=dataclasses.replace(st.sim, world=world))
    return simulate(st, generate(seed)).summary


def _rendered(world: str, seeds: range) -> list[dict]:
    """Fully rendered missions on tuning arenas."""
    with multiprocessing.get_context("spawn").Pool(min(2, os.cpu_count() or 1)) as pool:
        summaries = pool.map(_render_run, [(seed, world) for seed in seeds])
    done = sum(s["success"] for s in summaries)
    mean = sum(s["time_s"] for s in summaries) / len(summaries)
    print(f"\nrendered missions ({world}): {done} of {len(seeds)} succeeded, mean {mean:.1f} s")
    return summaries


def test_rendered_missions_in_the_realistic_world_meet_the_goal():
    """Goal: 95 % with full rendering in the realistic world; on 10 tuning arenas, at most
    one failure (the same rule as the faults alone)."""
    summaries = _rendered("realistic", range(100, 110))
    assert sum(s["success"] for s in summaries) >= 9


# -- the command line -----------------------------------------------------------------------

def _corral(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([*CORRAL, *args], capture_output=True,
                          text=True, timeout=300, cwd=cwd)


def test_sim_json_is_exactly_the_fixed_summary(tmp_path):
    proc = _corral("sim", "--seed", "3", "--perception", "model", "--json", "--out",
                   str(tmp_path))
    s = json.loads(proc.stdout)
    assert list(s) == ["scenario", "success", "time_s", "blue_collected", "blue_delivered",
                       "red_collected", "red_touched", "wall_hits", "ticks", "planner",
                       "world", "reason"]
    assert s["world"] == "realistic"  # the default world
    assert proc.returncode == (0 if s["success"] else 1)
    assert s["scenario"] == "seed-3" and s["planner"] == "optimal"
    assert isinstance(s["time_s"], float) and isinstance(s["ticks"], int)


def test_sim_without_flags_says_where_the_picture_is(tmp_path):
    proc = _corral("sim", "--perception", "model", cwd=tmp_path)
    assert "picture: runs/seed-1/trajectory.png" in proc.stdout
    assert (tmp_path / "runs" / "seed-1" / "trajectory.png").is_file()


def test_sim_greedy_planner_flag(tmp_path):
    s = json.loads(_corral("sim", "--seed", "3", "--perception", "model", "--planner",
                           "greedy", "--json", "--out", str(tmp_path)).stdout)
    assert s["planner"] == "greedy"


def test_sim_bad_scenario_is_one_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\n")
    proc = _corral("sim", "--scenario", str(bad))
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
    assert "bad.yaml" in proc.stderr and "missing" in proc.stderr


def test_tree_prints_dot_and_statuses(tmp_path):
    proc = _corral("tree")
    assert proc.returncode == 0 and "TrackBlue 1" in proc.stdout
    for leg in ("1", "2", "3", "home", "fetch"):  # every leg: routed, and watched for progress
        assert f"FollowRoute {leg}" in proc.stdout and f"Progress guard {leg}" in proc.stdout
    for step in ("Watch pick-ups", "Check pick-up 3", "Every ball held?", "SearchFromVantage"):
        assert step in proc.stdout
    assert _corral("tree", "--ascii").stdout.count("Ball") >= 3
    dot = tmp_path / "tree.dot"
    assert _corral("tree", "--dot", str(dot)).returncode == 0
    assert dot.read_text().lstrip().startswith("digraph")
    _corral("sim", "--seed", "3", "--perception", "model", "--out", str(tmp_path))
    status = _corral("tree", "--status", str(tmp_path / "tree.json")).stdout
    assert "SUCCESS" in status or "✓" in status


def test_run_without_a_camera_is_one_line():
    proc = _corral("run")
    assert proc.returncode == 2
    assert "no RealSense camera connected" in proc.stderr and "Traceback" not in proc.stderr
    assert "settings:" in proc.stdout


def test_trajectory_picture_is_drawn(settings, tmp_path):
    simulate(_model(settings), generate(2), tmp_path)
    import cv2
    img = cv2.imread(str(tmp_path / "trajectory.png"))
    assert img is not None and img.shape[1] > 800
    assert math.isfinite(float(img.mean()))


def test_tree_status_file_that_is_not_one_is_one_line(tmp_path):
    bad = tmp_path / "tree.json"
    bad.write_text('{"Mission": "MAYBE"}')
    proc = _corral("tree", "--status", str(bad))
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
    assert "Mission: expected one of SUCCESS, FAILURE, RUNNING, INVALID, got 'MAYBE'" in \
        proc.stderr and "Traceback" not in proc.stderr
