"""The runner's rules (trees/runner.py): STOP when no behaviour commands and on an error; the
tick log."""

from __future__ import annotations

import json

import py_trees
import pytest

from corral.sim.scenario import generate
from corral.transport.codec import STOP, MotionCommand
from corral.trees.run.simulate import simulate
from corral.trees.runner import MissionError, Runner
from tests.mission_harness import Script, model_settings


def test_no_command_written_means_stop(settings):
    """A tree whose behaviour writes nothing, after a tick that commanded motion: the
    runner's own fallback sends STOP (the mission's Survey writes STOP itself, so a whole
    mission would not show it)."""
    import py_trees

    from corral.behaviours.blackboard import COMMAND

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
                         "confirmed", "pose", "pose_cov", "gains", "gains_sigma", "drift",
                         "contacts", "response_error", "mission"}  # docs/contracts.md
    assert last["running"][0] == "Mission" and len(last["command"]) == 5
    assert len(last["observation"]["blue"]) == 3
    assert last["mission"]["held"] == [] and last["mission"]["missing"] == []
    assert set(last["mission"]["route"]) == {"leg", "points", "replans", "forced", "stalls",
                                             "handed"}


def test_the_logs_carry_what_is_held(settings, tmp_path):
    """A whole mission: the tick log's last line and run.mcap's /mission hold every pick-up."""
    from mcap.reader import make_reader
    result = simulate(model_settings(settings), generate(3), tmp_path)
    assert result.summary["success"]
    last = json.loads((tmp_path / "ticks.jsonl").read_text().splitlines()[-1])
    assert len(last["mission"]["held"]) == 3
    with open(tmp_path / "run.mcap", "rb") as f:
        held = [json.loads(m.data)["held"] for _, ch, m in make_reader(f).iter_messages()
                if ch.topic == "/mission"]
    assert held and len(held[-1]) == 3 and all(h["sure"] in (True, False) for h in held[-1])


