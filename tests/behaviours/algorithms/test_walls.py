"""The body against the walls (behaviours/algorithms/walls.py), by a believed pose."""

from __future__ import annotations

import math

import numpy as np
import pytest

from corral.behaviours.algorithms.walls import corners, gap, room, wall_gaps, walls
from corral.perception.geometry import Pose2


def test_the_corners_are_the_body_turned_with_the_pose(b):
    arena = b.arena
    hl, hw = arena.body_length_m / 2, arena.body_width_m / 2
    square = np.array(sorted(corners(Pose2(1.0, 0.0, 0.0), arena)))
    assert square == pytest.approx(np.array([(1 - hl, -hw), (1 - hl, hw), (1 + hl, -hw),
                                             (1 + hl, hw)]))
    turned = np.array(sorted(corners(Pose2(1.0, 0.0, math.pi / 2), arena)))
    assert turned == pytest.approx(np.array([(1 - hw, -hl), (1 - hw, hl), (1 + hw, -hl),
                                             (1 + hw, hl)]))


def test_each_wall_s_gap_is_the_nearest_corner_s_and_negative_beyond_it(b):
    arena = b.arena
    hl, hw = arena.body_length_m / 2, arena.body_width_m / 2
    back, far, right, left = walls(arena)
    body = corners(Pose2(1.0, 0.5, 0.0), arena)
    assert gap(back, body) == pytest.approx(1.0 - hl)
    assert gap(far, body) == pytest.approx(arena.length_m - 1.0 - hl)
    assert gap(left, body) == pytest.approx(arena.width_m / 2 - 0.5 - hw)
    assert gap(right, body) == pytest.approx(arena.width_m / 2 + 0.5 - hw)
    assert gap(back, corners(Pose2(hl / 2, 0.0, 0.0), arena)) < 0  # half through the wall


def test_the_room_ahead_stops_at_the_wall_margin(b):
    arena = b.arena
    hl = arena.body_length_m / 2
    facing_back = Pose2(1.2, 0.0, math.pi)
    assert room(facing_back, 1.0, 0.0, arena) == pytest.approx(1.2 - hl - arena.wall_margin_m)
    assert room(facing_back, -1.0, 0.0, arena) == pytest.approx(
        arena.length_m - 1.2 - hl - arena.wall_margin_m)
    inside_the_margin = Pose2(hl + arena.wall_margin_m / 2, 0.0, math.pi)
    assert room(inside_the_margin, 1.0, 0.0, arena) == 0.0


def test_wall_gaps_are_the_gaps_of_the_body_moved_by_each_offset(b):
    arena = b.arena
    pose = Pose2(1.5, -0.4, 0.7)
    us, vs = np.array([0.0, 0.3, -0.2]), np.array([0.0, -0.1, 0.25])
    got = wall_gaps(pose, arena, us, vs)
    for u, v, g in zip(us, vs, got, strict=True):
        moved = Pose2(*pose.apply((u, v)), pose.yaw)
        assert g == pytest.approx(min(gap(w, corners(moved, arena)) for w in walls(arena)))
