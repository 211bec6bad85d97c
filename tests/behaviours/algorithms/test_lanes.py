"""The dodge's pure geometry (behaviours/algorithms/lanes.py): sides, profiles, the detour."""

from __future__ import annotations

import math

import pytest

from corral.behaviours.algorithms.lanes import LEFT, RIGHT, SHUT, choose_side, detour, lane_dodge
from corral.perception.geometry import Pose2

INF = {LEFT: math.inf, RIGHT: math.inf}


@pytest.mark.parametrize(("reds", "red", "blocked", "keep", "side"), [
    ([(0.7, 0.05)], (0.7, 0.05), None, None, RIGHT),   # away from a ball on the left
    ([(0.7, -0.05)], (0.7, -0.05), None, None, LEFT),  # ... and from one on the right
    ([(0.7, 0.05)], (0.7, 0.05), RIGHT, None, LEFT),   # the side that did not clear is shut
    ([(0.7, 0.05)], (0.7, 0.05), None, LEFT, LEFT),    # a dodge just done keeps its side
    ([(0.7, 0.0), (0.05, 0.3), (0.05, -0.3)], (0.7, 0.0), None, None, SHUT),  # boxed in
])
def test_choose_side_table(b, reds, red, blocked, keep, side):
    assert choose_side(tuple(reds), red, b.avoid, INF, blocked, keep) == side


def test_choose_side_shuts_a_side_the_walls_leave_no_room_on(b):
    reds = ((0.7, 0.05),)  # away is right, but the right wall is 5 cm off
    assert choose_side(reds, reds[0], b.avoid, {LEFT: math.inf, RIGHT: 0.05}, None) == LEFT


@pytest.mark.parametrize(("red", "profile"), [((0.45, 0.0), "near"), ((0.7, 0.0), "far")])
def test_lane_dodge_picks_the_profile_by_the_ball_s_range(b, red, profile):
    side, (forward, lateral) = lane_dodge((red,), b.avoid, b.arena, None, None, None)
    avoid = b.avoid
    want = (avoid.near_forward, avoid.near_lateral) if profile == "near" else \
        (avoid.far_forward, avoid.far_lateral)
    assert side in (LEFT, RIGHT) and (forward, lateral) == want


def test_lane_dodge_reads_the_walls_from_the_pose(b):
    """The body hugs the left wall: only right is open, whichever side the ball is on."""
    arena = b.arena
    y = arena.width_m / 2 - arena.body_width_m / 2 - arena.wall_margin_m
    side, _ = lane_dodge(((0.7, -0.05),), b.avoid, arena, Pose2(2.5, y, 0.0), None, None)
    assert side == RIGHT


def test_detour_finds_a_corner_clear_of_every_red_ball(b):
    reds = ((0.7, 0.0), (0.05, 0.3), (0.05, -0.3))
    corner = detour(reds, (2.0, 0.0), 0.45, b.avoid, b.arena, Pose2(2.0, 0.0, 0.0))
    assert corner is not None and math.hypot(*corner) > 0.0
    for px, py in reds:  # the corner keeps the detour's box around each ball
        assert abs(corner[0] - px) >= b.avoid.detour_ahead_m - 1e-9 or \
            abs(corner[1] - py) >= b.avoid.detour_lateral_m - 1e-9


def test_detour_is_none_when_the_walls_close_every_way(b):
    arena = b.arena  # in the corner by the basket wall, facing it, balls all round
    pose = Pose2(arena.body_length_m / 2 + arena.wall_margin_m + 0.01,
                 arena.width_m / 2 - arena.body_width_m / 2 - arena.wall_margin_m, math.pi)
    reds = ((0.45, 0.0), (0.0, -0.35), (-0.45, 0.0))
    assert detour(reds, (3.0, -1.0), 0.45, b.avoid, arena, pose) is None
