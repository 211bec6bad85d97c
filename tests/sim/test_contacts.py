"""Contacts as a family (sim/world.py, #52): the roller, the lift, the floor, knocks, release.

Each effect alone, in a world whose only fault is that one (the ideal profile otherwise),
measured on the simulator's own balls.
"""

from __future__ import annotations

import dataclasses
import math

from corral.perception.geometry import Pose2
from corral.sim.faults import Faults
from corral.sim.scenario import Scenario, ScenarioBall
from corral.sim.world import World
from corral.transport.codec import MotionCommand


def _world(settings, balls, seed=3, start=(1.0, 0.0, 0.0), **contact):
    sc = Scenario("t", 5.0, 3.0, start, ((0.05, 0.3), (0.05, -0.3)), tuple(balls), seed)
    p = dataclasses.replace(settings.sim.worlds.ideal, **contact)
    return World(sc, settings.sim, faults=Faults(p, seed, (5.0, 3.0), 0.25))


def _drive(world, cmd, seconds, dt=1 / 30):
    for _ in range(int(round(seconds / dt))):
        world.step(cmd, dt)


def _taken(settings, forward: float, y: float, seeds=range(40), **contact) -> float:
    """The share of balls the roller takes in, met at command ``forward``, ``y`` off."""
    n = 0
    for seed in seeds:
        w = _world(settings, [ScenarioBall("blue", 1.6, y)], seed=seed, **contact)
        _drive(w, MotionCommand(forward=forward), 0.45 / (forward * 0.5))
        _drive(w, MotionCommand(), 0.5)  # the push ends just past the ball, as a push would
        n += w.balls[0].state == "carried"
    return n / len(seeds)


def test_the_roller_refuses_more_balls_met_fast_than_slow(settings):
    roller = {"refuse_slow": 0.02, "refuse_above_mps": 0.2, "refuse_per_mps": 2.5,
              "bounce": 0.6}
    slow, fast = _taken(settings, 0.3, 0.0, **roller), _taken(settings, 1.0, 0.0, **roller)
    assert slow >= 0.9 and fast <= 0.75, (slow, fast)  # some refused are met again, slower


def test_the_roller_refuses_more_balls_off_its_middle(settings):
    roller = {"refuse_edge": 0.8, "bounce": 0.6}
    assert _taken(settings, 0.4, 0.0, **roller) == 1.0
    assert _taken(settings, 0.4, 0.09, **roller) <= 0.6


def test_a_refused_ball_is_knocked_ahead_and_toward_its_side(settings):
    w = _world(settings, [ScenarioBall("blue", 1.6, 0.05)], refuse_slow=1.0, bounce=0.8,
               roll_time_s=0.6)
    _drive(w, MotionCommand(forward=1.0), 1.0)
    _drive(w, MotionCommand(), 1.5)
    refused = [e for e in w.events if e.kind == "refuse"]
    ball, front = w.balls[0], w.pose[0] + 0.2
    assert refused and ball.state == "floor"
    assert ball.x > front + 0.1 and ball.y > 0.05 + 0.02, (ball.x, front, ball.y)


def test_a_perfect_roller_takes_in_every_ball_at_any_speed(settings):
    assert _taken(settings, 1.0, 0.09, seeds=range(10)) == 1.0


def test_the_mouth_takes_nothing_in_until_the_lift_is_down(settings):
    w = _world(settings, [ScenarioBall("blue", 1.28, 0.0)], lift_travel_s=1.0)
    _drive(w, MotionCommand(lift=1.0), 1.2)
    assert w.lift == 1.0
    _drive(w, MotionCommand(forward=0.6), 0.5)  # the lift still on its way down
    assert w.lift > 0.0 and w.balls[0].state == "floor" and w.balls[0].x > 1.3
    _drive(w, MotionCommand(forward=0.6), 1.5)
    assert w.balls[0].state == "carried"


def test_a_floor_with_a_longer_roll_time_sends_a_brushed_ball_farther(settings):
    def rolled(roll_time_s: float) -> float:
        w = _world(settings, [ScenarioBall("red", 1.6, 0.16)], roll=2.0, roll_max_mps=0.4,
                   roll_time_s=roll_time_s)
        _drive(w, MotionCommand(forward=0.6), 2.0)
        _drive(w, MotionCommand(forward=-0.6), 0.5)
        _drive(w, MotionCommand(), 3.0)
        return w.balls[0].x
    assert rolled(1.0) > rolled(0.2) + 0.1


def test_balls_that_meet_knock_each_other_on(settings):
    def struck(knock: float) -> tuple[float, float]:
        w = _world(settings, [ScenarioBall("red", 1.7, 0.0), ScenarioBall("blue", 1.75, 0.0)],
                   knock=knock)
        w.balls[0].vx = 0.4  # the red ball rolls into the blue one
        _drive(w, MotionCommand(), 2.0)
        return w.balls[1].x, math.dist((w.balls[0].x, w.balls[0].y),
                                       (w.balls[1].x, w.balls[1].y))
    (still, _), (knocked, apart) = struck(0.0), struck(0.8)
    assert still == 1.75  # passed through, as before
    assert knocked > 1.8 and apart >= 0.0899
    w = _world(settings, [ScenarioBall("red", 1.7, 0.0), ScenarioBall("blue", 1.75, 0.0)],
               knock=0.8)
    w.balls[0].vx = 0.4
    _drive(w, MotionCommand(), 0.5)
    assert [(e.kind, e.ball) for e in w.events] == [("knock", 1)]


def _at_basket(settings, **contact):
    balls = [ScenarioBall("blue", 0.5, 0.0), ScenarioBall("blue", 0.62, 0.0),
             ScenarioBall("blue", 0.74, 0.0)]
    w = _world(settings, balls, start=(1.1, 0.0, math.pi), **contact)
    _drive(w, MotionCommand(forward=0.4), 3.3)
    assert all(b.state == "carried" for b in w.balls)
    _drive(w, MotionCommand(lift=1.0), 0.6)
    return w


def test_released_balls_leave_the_mouth_one_by_one(settings):
    w = _at_basket(settings, release_interval_s=0.3, roller_travel_s=0.2)
    _drive(w, MotionCommand(lift=1.0, roller=1.0), 0.4)
    assert sum(b.state == "delivered" for b in w.balls) == 0  # the roller still turning
    _drive(w, MotionCommand(lift=1.0, roller=1.0), 0.3)
    assert sum(b.state == "delivered" for b in w.balls) == 1
    _drive(w, MotionCommand(lift=1.0), 0.5)  # the roller stopped: the rest stay in
    assert sum(b.state == "carried" for b in w.balls) == 2
    _drive(w, MotionCommand(lift=1.0, roller=1.0), 1.0)
    assert all(b.state == "delivered" for b in w.balls)


def test_a_release_that_spills_leaves_a_ball_on_the_floor_beside_the_body(settings):
    w = _at_basket(settings, release_spill=1.0)
    _drive(w, MotionCommand(lift=1.0, roller=1.0), 0.2)
    assert all(b.state == "floor" for b in w.balls) and w.events[-1].kind == "spill"
    _drive(w, MotionCommand(lift=1.0), 2.0)
    for b in w.balls:  # beside the body, rolled out from the basket wall
        rel = Pose2(*w.pose).relative((b.x, b.y))
        assert abs(rel[1]) > settings.sim.body_width_m / 2 and b.x > 0.1, (rel, b.x)
