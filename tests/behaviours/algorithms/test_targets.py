"""What the robot heads for (behaviours/algorithms/targets.py): the ball to line up with, the
basket's middle, and their bearing."""

from __future__ import annotations

import math

import pytest

from corral.behaviours.algorithms.targets import pick_target, target_bearing, target_point
from corral.perception.observation import Observation
from tests.behaviour_harness import balls

CORRIDOR_M = 0.2


def test_the_nearest_ball_in_the_corridor_beats_a_more_central_farther_one():
    near_aside, far_centre = balls([(0.8, 0.15), (2.0, 0.0)])
    assert pick_target((far_centre, near_aside), CORRIDOR_M) == near_aside


def test_with_none_in_the_corridor_the_most_central_ball_is_taken():
    wide, less_wide = balls([(0.5, 0.6), (1.5, -0.5)])  # bearings 50° and 18°
    assert pick_target((wide, less_wide), CORRIDOR_M) == less_wide
    assert pick_target((), CORRIDOR_M) is None


def test_the_goal_is_the_middle_of_the_green_balls_seen():
    obs = Observation(0.0, balls([(1.0, 0.0)]), (), balls([(2.0, 0.4), (2.2, -0.2)]))
    assert target_point(obs, goal=True, corridor_m=CORRIDOR_M) == pytest.approx((2.1, 0.1))
    assert target_point(obs, goal=False, corridor_m=CORRIDOR_M) == (1.0, 0.0)
    no_green = Observation(0.0, balls([(1.0, 0.0)]), (), ())
    assert target_point(no_green, goal=True, corridor_m=CORRIDOR_M) is None
    assert target_point(None, goal=False, corridor_m=CORRIDOR_M) is None


def test_the_bearing_is_that_of_the_target_point():
    obs = Observation(0.0, balls([(1.0, 1.0)]), (), ())
    assert target_bearing(obs, goal=False, corridor_m=CORRIDOR_M) == pytest.approx(math.pi / 4)
    assert target_bearing(obs, goal=True, corridor_m=CORRIDOR_M) is None
