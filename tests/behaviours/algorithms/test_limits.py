"""The filters' limits solved together (behaviours/algorithms/limits.py)."""

from __future__ import annotations

import math

import pytest

from corral.behaviours.algorithms.limits import Limit, allowed, box, nearest_within

LIMITS = [Limit((0.6, -0.8), 0.0, "a"), Limit((0.0, 1.0), 0.0, "b"), Limit((1.0, 0.0), 0.5, "c"),
          *box("box")]


@pytest.mark.parametrize("wanted", [(0.9, 0.9), (0.5, -0.6), (-0.3, 0.4), (0.2, -0.1),
                                    (-2.0, -2.0)])
def test_the_nearest_allowed_command_is_the_nearest_point_of_the_polygon(wanted):
    """Against a fine grid of the square: no allowed point is nearer the wanted one."""
    got = nearest_within(wanted, LIMITS)
    assert all(lim.holds(got, 1e-7) for lim in LIMITS)
    grid = [(x / 100, y / 100) for x in range(-100, 101) for y in range(-100, 101)]
    best = min(math.dist(p, wanted) for p in grid if all(lim.holds(p) for lim in LIMITS))
    assert math.dist(got, wanted) <= best + 1e-9


def test_a_command_within_every_limit_is_left_as_it_is():
    assert allowed((-0.5, -0.2), LIMITS) == ((-0.5, -0.2), [])


def test_a_soft_limit_gives_way_where_the_hard_ones_leave_no_room_for_it():
    """Pinned: no motion toward +y (hard) and a push toward +y wanted (soft): it stands on
    that axis, and names who the wanted command broke."""
    limits = [Limit((0.0, 1.0), 0.0, "wall"), Limit((0.0, -1.0), -0.2, "push", hard=False),
              *box("box")]
    got, broken = allowed((0.3, 0.0), limits)
    assert got == pytest.approx((0.3, 0.0)) and broken == ["push"]
