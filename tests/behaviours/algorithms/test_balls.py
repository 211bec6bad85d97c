"""The ball model alone (behaviours/algorithms/balls.py), its sightings taken from the
simulator's balls: a resting ball, a rolling one, the friction learned from a roll."""

from __future__ import annotations

import dataclasses
import math
import random

import numpy as np
import pytest

from corral.behaviours.algorithms.balls import RESTING, ROLLING, BallModel, Body, sighting_noise
from corral.transport.codec import STOP
from tests.sim_wheels import sim_arena

DT = 1 / 30


def model(settings, **changes) -> BallModel:
    b = settings.behaviours
    return BallModel(dataclasses.replace(b.balls, **changes),
                     Body.of(b.arena, settings.detector.ball_diameter_m / 2))


def sigma(tr, floor_m: float) -> float:
    return math.sqrt(max(np.linalg.eigvalsh(tr.own(floor_m))))


def test_a_resting_balls_sigma_shrinks_with_sightings_to_its_floor(settings):
    """Each noisy sighting of a ball lying still narrows its σ, down to the floor that
    frames which err alike never get under; its place converges on the world's ball."""
    world = sim_arena(settings, (("blue", 2.5, 0.4),))
    m, rng, noise = model(settings), random.Random(1), 0.03
    R = sighting_noise(noise)
    truth = (world.balls[0].x, world.balls[0].y)
    tr = m.new_track("blue", (truth[0] + rng.gauss(0, noise), truth[1] + rng.gauss(0, noise)),
                     R, np.zeros((2, 2)), 0.0)
    floor = settings.behaviours.balls.frames_floor_m
    sigmas = [sigma(tr, floor)]
    for k in range(1, 40):
        world.step(STOP, DT)
        m.predict(DT)
        m.update(tr, (world.balls[0].x + rng.gauss(0, noise),
                      world.balls[0].y + rng.gauss(0, noise)), R, np.zeros((2, 2)), k * DT)
        sigmas.append(sigma(tr, floor))
    assert tr.state == RESTING
    assert all(b <= a + 1e-12 for a, b in zip(sigmas, sigmas[1:], strict=False)), sigmas
    assert sigmas[1] < sigmas[0] and sigmas[3] < sigmas[0] / 1.5, sigmas[:4]
    assert sigmas[-1] == pytest.approx(floor, rel=0.05)
    assert math.dist(tr.xy, truth) < 2 * noise / math.sqrt(10)


def roll(settings, vy: float, seconds: float):
    """A ball of the simulator's set rolling sideways at ``vy``: the world, and its path."""
    world = sim_arena(settings, (("blue", 2.5, 0.0),))
    world.balls[0].vy = vy
    path = [(0.0, world.balls[0].x, world.balls[0].y)]
    for k in range(1, round(seconds / DT) + 1):
        world.step(STOP, DT)
        path.append((k * DT, world.balls[0].x, world.balls[0].y))
    return world, path


def test_a_rolling_balls_stop_is_predicted_from_its_first_sightings(settings):
    """Seen for 0.3 s while it rolls, the ball is rolling, and the model says
    where it will stop (the world's own friction its prior) within a few centimetres,
    long before it does."""
    world, path = roll(settings, 0.4, 2.0)
    m = model(settings, roll_time_s=world.ROLL_TIME_S)
    R = sighting_noise(0.005)
    tr = m.new_track("blue", path[0][1:], R, np.zeros((2, 2)), 0.0)
    for t, x, y in path[1:10]:
        m.predict(DT)
        m.update(tr, (x, y), R, np.zeros((2, 2)), t)
    assert tr.state == ROLLING
    (est,) = m.estimates()
    stop = est.stop()
    end = path[-1][1:]
    assert abs(stop[1] - end[1]) < 0.03, (stop, end)
    assert abs(end[1] - path[9][2]) > 0.03  # it had far to go still


def test_the_friction_is_learned_from_a_roll_seen_to_its_end(settings):
    """A model that believes balls roll on for a second watches one of the world's (which
    stop in 0.3 s) roll to rest: its friction moves most of the way to the world's."""
    world, path = roll(settings, 0.5, 1.5)
    prior = 1.0
    m = model(settings, roll_time_s=prior, roll_prior_weight=0.5)
    R = sighting_noise(0.003)
    tr = m.new_track("blue", path[0][1:], R, np.zeros((2, 2)), 0.0)
    tr.state = ROLLING
    tr.m[3] = 0.5  # seen set rolling (a push)
    tr.P[3, 3] = 0.1 ** 2
    for t, x, y in path[1:]:
        m.predict(DT)
        if tr.state != ROLLING:
            break
        m.update(tr, (x, y), R, np.zeros((2, 2)), t)
    assert tr.state == RESTING
    assert abs(m.roll_time_s - world.ROLL_TIME_S) < 0.5 * abs(prior - world.ROLL_TIME_S), \
        m.roll_time_s


def test_a_landmark_fix_carries_the_balls_the_erring_pose_placed(settings):
    """The pose erred 8 cm to the right when a ball just ahead was seen: the ball was placed
    8 cm right of the world's too. A landmark fix corrects the pose; the ball seen a moment
    ago moves with it onto the world's ball, where the camera saw it from the body. A ball
    seen long before the pose went wrong stays where it was seen."""
    from corral.perception.geometry import Pose2
    world = sim_arena(settings, (("blue", 1.2, 0.3), ("blue", 3.0, -1.0)))
    m, R = model(settings), sighting_noise(0.01)
    true_pose, erring = Pose2(0.6, 0.3, 0.0), Pose2(0.6, 0.22, 0.0)
    near, far = ((b.x, b.y) for b in world.balls)
    old = m.new_track("blue", far, R, np.zeros((2, 2)), 0.0)  # seen at the start, right
    new = m.new_track("blue", erring.apply(true_pose.relative(near)), R, np.zeros((2, 2)), 5.0)
    assert math.dist(new.xy, near) > 0.07
    m.carry(erring, true_pose, since=5.0 - settings.behaviours.balls.carry_s)
    assert math.dist(new.xy, near) < 1e-9 and old.xy == far
