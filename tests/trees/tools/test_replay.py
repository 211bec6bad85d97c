"""What the tree read, in the log (trees/logs/ticklog.py), and ``corral replay``.

Simulated runs are logged, read back and re-ticked: to the bit with the settings they had,
with the first difference reported under others; bad logs are one line each.
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
from pathlib import Path

import py_trees
import pytest
from hypothesis import given
from hypothesis import strategies as st
from mcap.writer import Writer
from py_trees.common import Status

from corral.perception.floor import FloorEstimate
from corral.perception.observation import Ball, Observation
from corral.sim.scenario import generate
from corral.trees.logs.reader import LogError, read_run, without_sim_only
from corral.trees.logs.ticklog import (
    RUN_SCHEMA,
    TICK_SCHEMA,
    observation_from_json,
    observation_json,
)
from corral.trees.run.simulate import simulate
from corral.trees.runner import Runner, node_paths
from corral.trees.tools.replay import replay, tree_at
from tests.command import CORRAL

floats = st.floats(-10, 10, allow_nan=False)
balls = st.tuples(floats, floats, st.floats(0, 10), st.floats(0, 60)).map(lambda t: Ball(*t))


@given(st.lists(balls, max_size=3), st.lists(balls, max_size=3), floats, floats,
       st.sampled_from(["configured", "fitted", "held"]), st.booleans())
def test_an_observation_comes_back_from_its_json_equal_to_the_bit(blue, red, stamp, pitch,
                                                                  source, late):
    obs = Observation(stamp=stamp, blue=tuple(blue), red=tuple(red), frame=7,
                      blue_hidden_behind=0 if blue else None,
                      floor=FloorEstimate(pitch, -pitch / 3, 0.3, source, 12),
                      received=stamp + 0.1 if late else None)
    text = json.dumps(observation_json(obs))
    assert observation_from_json(json.loads(text)) == obs
    assert observation_from_json(None) is None


def _settings(settings, perception: str, limit_s: float):
    return dataclasses.replace(settings, sim=dataclasses.replace(
        settings.sim, perception=perception, time_limit_s=limit_s))


@pytest.fixture(scope="module")
def runs(settings, tmp_path_factory):
    """A whole modelled mission (harsh) and 8 s of a rendered one (realistic), logged."""
    out = {}
    for name, s, seed in (("model", dataclasses.replace(_settings(settings, "model", 120.0),
                                                        sim=dataclasses.replace(
                                                            settings.sim, perception="model",
                                                            world="harsh")), 7),
                          ("render", _settings(settings, "render", 8.0), 3)):
        folder = tmp_path_factory.mktemp(name)
        result = simulate(s, generate(seed), folder)
        out[name] = (result, folder)
    return out


def test_each_tick_logs_what_the_tree_read_and_did_in_both_logs(runs):
    result, folder = runs["model"]
    lines = [json.loads(line) for line in (folder / "ticks.jsonl").read_text().splitlines()]
    data = read_run(folder / "run.mcap")
    assert data.ticks == lines  # the same record in ticks.jsonl and run.mcap's /tick
    assert len(lines) == result.runner.ticks and data.run["schema"] == RUN_SCHEMA
    assert data.run["origin"] == "sim" and data.run["sim_only"] == ["/pose/true", "/arena"]
    first_frame = next(r for r in lines if r["observation"] is not None)
    assert first_frame["fresh"] and first_frame["schema"] == TICK_SCHEMA
    ball = first_frame["observation"]["blue"][0]
    assert set(ball) == {"x", "y", "range", "bearing", "radius_px"}
    assert first_frame["observation"]["received"] > first_frame["observation"]["stamp"]
    assert {"clock", "link", "wanted", "command", "filtered", "transitions", "pose", "gains",
            "drift", "confirmed", "mission"} <= set(first_frame)
    # the command before the filters is the one sent unless a filter changed it
    assert all((r["wanted"] != r["command"]) == bool(r["filtered"]) for r in lines
               if r["wanted"] != [0.0] * 5)
    # the status changes, by path, add up to every node's status at the end
    statuses = dict.fromkeys(result.runner.paths, "INVALID")
    for r in lines:
        for path, before, after in r["transitions"]:
            assert statuses[path] == before and before != after
            statuses[path] = after
    assert statuses == {p: n.status.name for p, n in zip(result.runner.paths,
                                                          result.runner.nodes, strict=True)}


def test_status_changes_are_logged_by_path_from_and_to():
    class Flip(py_trees.behaviour.Behaviour):
        def update(self) -> Status:
            self.n = getattr(self, "n", 0) + 1
            return Status.RUNNING if self.n < 2 else Status.SUCCESS

    root = py_trees.composites.Sequence("Root", memory=False, children=[Flip("A"), Flip("B")])
    assert sorted(node_paths(root)) == ["Root", "Root/A", "Root/B"]
    runner = Runner(root, clock=lambda: 0.0, perceive=lambda: None, send=lambda c: None,
                    link_healthy=lambda: True, records=True)
    runner.tick()
    assert sorted(runner.record["transitions"]) == [["Root", "INVALID", "RUNNING"],
                                                    ["Root/A", "INVALID", "RUNNING"]]
    runner.tick()
    assert ["Root/A", "RUNNING", "SUCCESS"] in runner.record["transitions"]
    assert ["Root/B", "INVALID", "RUNNING"] in runner.record["transitions"]
    quiet = Runner(py_trees.behaviours.Running("R"), clock=lambda: 0.0, perceive=lambda: None,
                   send=lambda c: None, link_healthy=lambda: True)
    quiet.tick()
    assert quiet.record == {}  # no log, no records: a bench's missions make none


@pytest.mark.parametrize("name", ["model", "render"])
def test_replay_with_the_runs_settings_gives_every_command_to_the_bit(runs, name):
    result, folder = runs[name]
    data = read_run(folder)
    replayed = replay(data, data.settings())
    assert replayed.ticks == result.runner.ticks
    assert replayed.same == replayed.ticks and replayed.first is None


def test_replay_under_other_settings_reports_the_first_tick_that_differs(runs, tmp_path):
    _, folder = runs["model"]
    other = tmp_path / "other.yaml"
    other.write_text("behaviours:\n  route:\n    speed: 0.6\n")
    done = subprocess.run([*CORRAL, "replay", str(folder / "run.mcap"), "--config", str(other)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 1, done.stderr
    assert "first difference at tick" in done.stdout
    assert "logged   command" in done.stdout and "replayed command" in done.stdout
    same = subprocess.run([*CORRAL, "replay", str(folder)], capture_output=True, text=True,
                          timeout=300)
    assert same.returncode == 0 and "100.0 %" in same.stdout


def test_replay_at_a_time_shows_the_tree_and_the_blackboard_there(runs):
    _, folder = runs["model"]
    data = read_run(folder)
    result = replay(data, data.settings(), at=5.0)
    assert 5.0 - 1e-6 <= result.stopped_at < 5.05
    text = tree_at(result)
    assert "Mission" in text and "[*]" in text  # statuses, as corral tree --status
    assert "/mission/pose" in text  # the blackboard
    until = replay(data, data.settings(), until=3.0)
    assert until.stopped_at <= 3.0 and until.ticks < result.ticks


def test_the_sim_only_channels_and_settings_can_be_stripped(runs, tmp_path):
    _, folder = runs["model"]
    stripped = tmp_path / "robot.mcap"
    without_sim_only(folder / "run.mcap", stripped)
    data = read_run(stripped)
    assert not {"/pose/true", "/arena"} & data.topics and "/tick" in data.topics
    assert "sim" not in data.run["settings"]
    assert data.ticks == read_run(folder).ticks


def _mcap(path: Path, records: dict[str, list[dict]]) -> Path:
    with path.open("wb") as f:
        w = Writer(f)
        w.start()
        for topic, messages in records.items():
            channel = w.register_channel(topic, "json", 0)
            for k, m in enumerate(messages):
                w.add_message(channel, k, json.dumps(m).encode(), k)
        w.finish()
    return path


def test_bad_logs_are_one_line_each(runs, tmp_path):
    _, folder = runs["model"]
    good = (folder / "run.mcap").read_bytes()
    (tmp_path / "cut.mcap").write_bytes(good[: len(good) // 2])
    (tmp_path / "text.mcap").write_text("not a log")
    _mcap(tmp_path / "old.mcap", {"/tree": [{"running": []}]})
    _mcap(tmp_path / "v2.mcap", {"/run": [{"schema": "corral.run/2", "tick_schema": "x"}],
                                 "/tick": [{}]})
    _mcap(tmp_path / "noticks.mcap", {"/run": [{"schema": RUN_SCHEMA,
                                                "tick_schema": TICK_SCHEMA}]})
    expected = {"cut.mcap": "truncated or damaged", "text.mcap": "not an MCAP file",
                "old.mcap": "no /run channel", "v2.mcap": "this corral reads corral.run/1",
                "noticks.mcap": "no /tick records", "missing.mcap": "no such file"}
    for name, words in expected.items():
        with pytest.raises(LogError, match=words):
            read_run(tmp_path / name)
        done = subprocess.run([*CORRAL, "replay", str(tmp_path / name)], capture_output=True,
                              text=True, timeout=120)
        assert done.returncode == 2 and words in done.stderr
        assert len(done.stderr.strip().splitlines()) == 1 and name in done.stderr
