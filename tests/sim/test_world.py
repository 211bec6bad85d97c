"""Arena physics (sim/world.py): pick-ups, pushes, walls, release at the basket."""

from __future__ import annotations

import math

from corral.perception.geometry import Pose2
from corral.sim.scenario import Scenario, ScenarioBall
from corral.sim.world import World
from corral.transport.codec import MotionCommand


def _world(settings, balls, start=(1.0, 0.0, 0.0)):
    sc = Scenario("t", 5.0, 3.0, start, ((0.05, 0.3), (0.05, -0.3)), tuple(balls), 1)
    return World(sc, settings.sim)


def _drive(world, cmd, seconds, dt=1 / 30):
    for _ in range(int(round(seconds / dt))):
        world.step(cmd, dt)


def test_driving_over_a_ball_with_the_module_down_picks_it_up(settings):
    w = _world(settings, [ScenarioBall("blue", 1.6, 0.02)])
    _drive(w, MotionCommand(forward=0.4), 3.0)
    assert w.balls[0].state == "carried" and not w.balls[0].touched
    assert [e.kind for e in w.events] == ["pickup"]


def test_with_the_module_up_the_ball_is_pushed_and_counted_as_touched(settings):
    w = _world(settings, [ScenarioBall("red", 1.6, 0.02)])
    _drive(w, MotionCommand(forward=0.4, lift=1.0), 3.0)
    assert w.balls[0].state == "floor" and w.red_touched == 1
    assert w.balls[0].x > 1.6 + 0.1  # pushed ahead
    assert [e.kind for e in w.events] == ["touch"]


def test_a_ball_beside_the_mouth_is_pushed_not_taken(settings):
    w = _world(settings, [ScenarioBall("red", 1.6, 0.14)])  # outside the opening
    _drive(w, MotionCommand(forward=0.4), 3.0)
    assert w.balls[0].state == "floor" and w.red_touched == 1
    front = w.pose[0] + settings.sim.body_length_m / 2
    assert w.balls[0].x >= front + 0.036 - 1e-9  # pushed ahead of the bumper


def test_a_wall_stops_the_body_and_counts_one_hit(settings):
    w = _world(settings, [], start=(4.3, 0.0, 0.0))
    _drive(w, MotionCommand(forward=0.5), 4.0)
    assert w.wall_hits == 1
    assert max(cx for cx, _ in w.corners(Pose2(*w.pose))) <= 5.0
    _drive(w, MotionCommand(forward=-0.5), 1.0)
    _drive(w, MotionCommand(forward=0.5), 3.0)
    assert w.wall_hits == 2


def test_release_at_the_basket_delivers(settings):
    w = _world(settings, [ScenarioBall("blue", 0.5, 0.0)], start=(0.9, 0.0, math.pi))
    _drive(w, MotionCommand(forward=0.4), 2.4)  # drive toward the basket over the ball
    assert w.balls[0].state == "carried"
    mouth_x, _ = w.mouth()
    assert mouth_x <= settings.sim.release_zone_m
    _drive(w, MotionCommand(lift=1.0, roller=1.0), 0.2)
    assert w.balls[0].state == "delivered" and w.events[-1].kind == "release"


def test_release_away_from_the_basket_drops_the_ball(settings):
    w = _world(settings, [ScenarioBall("blue", 2.0, 0.0)])
    _drive(w, MotionCommand(forward=0.4), 5.0)
    assert w.balls[0].state == "carried"
    _drive(w, MotionCommand(), 1.0)
    _drive(w, MotionCommand(lift=1.0, roller=1.0), 0.2)
    assert w.balls[0].state == "floor" and w.events[-1].kind == "drop"
