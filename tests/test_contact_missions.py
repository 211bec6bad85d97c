"""Contacts in whole missions (#52), each against the simulator's own balls: a refusal seen
and pushed again, the push slowed after it, a ball knocked into another found, a spill seen
and finished, and the roller learned from a handful of pushes.

Each world is the ideal one with one contact made real; the robot's roller prior is one
that pushes at full speed (as before #52) and looks at a pick-up unless the roller is
believed 99 % sure, so what it learns shows.
"""

from __future__ import annotations

import dataclasses
import json
import math

import pytest

from corral.sim.contacts import push_in
from corral.sim.scenario import Scenario, ScenarioBall
from corral.trees.run.simulate import SimResult, simulate
from corral.trees.settings import load_settings

FAST = dict(prior_taken=(0.98, 0.98, 0.97, 0.97, 0.97), prior_weight=(20.0, 10.0, 4.0, 3.0, 3.0),
            believe=0.99)
REDS = ((4.3, 1.0), (4.4, -0.9), (2.2, -1.1))


def _run(tmp_path, contact: dict, blues, seed: int) -> tuple[SimResult, list[dict]]:
    base = load_settings(extra={"sim": {"world": "fitted", "perception": "model"}})
    profile = dataclasses.replace(base.sim.worlds.ideal, **contact)
    settings = dataclasses.replace(
        base, sim=dataclasses.replace(base.sim, worlds=dataclasses.replace(
            base.sim.worlds, fitted=profile)),
        behaviours=dataclasses.replace(base.behaviours, intake=dataclasses.replace(
            base.behaviours.intake, **FAST)))
    arena = Scenario("contacts", 5.0, 3.0, (0.45, 0.0, 0.0), ((0.05, 0.3), (0.05, -0.3)),
                     tuple(ScenarioBall("blue", x, y) for x, y in blues)
                     + tuple(ScenarioBall("red", x, y) for x, y in REDS), seed)
    result = simulate(settings, arena, tmp_path, link="local")
    ticks = [json.loads(line) for line in (tmp_path / "ticks.jsonl").read_text().splitlines()]
    return result, ticks


@pytest.fixture(scope="module")
def refused(tmp_path_factory):
    """A roller that refuses most balls it meets at full speed: the first is refused."""
    return _run(tmp_path_factory.mktemp("refused"),
                {"refuse_above_mps": 0.3, "refuse_per_mps": 3.0, "bounce": 0.6,
                 "roll_time_s": 0.8}, ((1.6, 0.0), (2.8, 0.9), (3.3, -0.8)), 2)


def _model(result: SimResult):
    return next(n for n in result.runner.nodes if n.name == "Model the balls")


def test_a_refused_ball_is_seen_pushed_again_and_not_counted(refused):
    result, _ = refused
    world = result.robot.world
    refusal = next(e for e in world.events if e.kind == "refuse")
    seen = _model(result).refused
    assert seen and seen[0][0] - refusal.t < 1.5  # the look saw it within the second
    again = [e for e in world.events if e.kind == "pickup" and e.ball == refusal.ball]
    assert again and again[0].t > seen[0][0]  # pushed again, and taken in
    assert result.summary["success"]
    blue = [k for k, b in enumerate(world.scenario.balls) if b.color == "blue"]
    over = [tick.t for tick in result.trace if tick.t >= seen[0][0] + 0.1
            and tick.held > sum(1 for k in blue if not tick.on_floor[k])]
    assert not over  # once seen refused, never believed held while it was not


def test_a_push_is_slowed_after_a_refusal_at_speed(refused):
    result, ticks = refused
    seen = _model(result).refused[0][0]

    def pushes(before: bool) -> list[float]:
        return [t["command"][0] for t in ticks if t["running"][-1].startswith("TrackBlue")
                and t["doing"].startswith("push") and (t["t"] < seen) == before
                and t["command"][0] > 0]
    assert max(pushes(True)) == pytest.approx(1.0)  # at full speed until it was refused
    assert max(pushes(False)) < 0.8


def test_the_roller_is_learned_from_a_handful_of_pushes(refused):
    result, _ = refused
    learned = result.summary["contacts"]
    settings = load_settings()
    truth = push_in(settings.sim, result.robot.world.faults.p, 0.475, 60, 3,
                    settings.behaviours.track.push_past_m)
    belief = result.runner.watch.get("/mission/contacts").intake
    fast, _ = belief.reliability(0.5)
    pushes = sum(1 for e in result.robot.world.events if e.kind in ("pickup", "refuse"))
    assert pushes <= 6  # a handful
    assert abs(fast - truth) < abs(FAST["prior_taken"][-1] - truth) - 0.15, (fast, truth)
    assert learned["speed_mps"] < 0.45  # it pushes slower now


def test_a_ball_knocked_into_another_is_found_where_it_went(tmp_path):
    result, _ = _run(tmp_path, {"refuse_above_mps": 0.3, "refuse_per_mps": 5.0, "bounce": 0.9,
                                "roll_time_s": 1.0, "knock": 0.9},
                     ((1.6, 0.0), (1.9, 0.02), (3.3, -0.8)), 1)
    world = result.robot.world
    knock = next(e for e in world.events if e.kind == "knock" and e.color == "blue")
    start = world.scenario.balls[knock.ball]
    taken = next(e for e in world.events if e.kind == "pickup" and e.ball == knock.ball)
    assert math.dist((taken.x, taken.y), (start.x, start.y)) > 0.2  # it moved, and was found
    assert result.summary["success"], result.summary["reason"]


def test_a_release_that_spills_is_seen_and_finished(tmp_path):
    result, ticks = _run(tmp_path, {"release_spill": 0.5},
                         ((1.6, 0.0), (2.8, 0.9), (3.3, -0.8)), 3)
    world = result.robot.world
    spill = next(e for e in world.events if e.kind == "spill")
    checked = [t for t in ticks if t["t"] > spill.t and any(
        c[0].endswith("Check the release") and c[2] == "FAILURE" for c in t["transitions"])]
    assert checked  # the look after the release found the ball that bounced out
    assert [e.kind for e in world.events if e.t > spill.t][-1] == "release"
    assert result.summary["success"] and result.summary["blue_delivered"] == 3
