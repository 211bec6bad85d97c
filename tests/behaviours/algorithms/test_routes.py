"""Routes around remembered red balls (behaviours/algorithms/routes.py): the clearance grid, A*
and the legs."""

from __future__ import annotations

import math

from corral.behaviours.algorithms.routes import (
    clearance_grid,
    path_blocked,
    path_length,
    plan_route,
    routed_length,
    straight_clear,
)
from corral.perception.geometry import distance, segment_distance

SCREEN = ((3.0, -0.6), (3.0, 0.0), (3.0, 0.6))  # the red screen of tests/scenarios/hard


def clearance(points, reds) -> float:
    """The least distance from a red ball's centre to the route's legs, m."""
    return min(segment_distance(r, a, b) for r in reds
               for a, b in zip(points, points[1:], strict=False))


def test_the_grid_keeps_the_walls_and_the_red_balls_clear(b):
    grid = clearance_grid(SCREEN, b.arena, b.route)
    assert not grid.free[grid.cell((3.0, 0.2))]  # beside a red ball
    assert not grid.free[grid.cell((0.1, 0.0))]  # against the basket wall
    assert not grid.free[grid.cell((2.0, 1.45))]  # against a side wall
    assert grid.free[grid.cell((2.0, 0.0))] and grid.free[grid.cell((3.0, 1.0))]


def test_a_route_goes_round_the_screen_with_its_clearance(b):
    grid = clearance_grid(SCREEN, b.arena, b.route)
    path = plan_route((3.8, 0.0), (0.8, 0.0), 0.1, grid)
    assert path is not None and path[0] == (3.8, 0.0)
    assert distance(path[-1], (0.8, 0.0)) <= 0.1 + grid.cell_m
    assert clearance(path, SCREEN) >= b.route.red_clear_m - grid.cell_m
    assert all(abs(y) <= b.arena.width_m / 2 - b.route.wall_clear_m + grid.cell_m
               for _, y in path)
    assert len(path) <= 6  # cut to straight legs, not one waypoint a cell
    assert path_length(path) < 2 * distance((3.8, 0.0), (0.8, 0.0))


def test_no_route_through_a_wall_of_red_balls(b):
    wall = [(2.5, y / 10) for y in range(-15, 16, 3)]
    assert plan_route((4.0, 0.0), (0.8, 0.0), 0.1, clearance_grid(wall, b.arena, b.route)) \
        is None


def test_a_start_inside_the_clearance_steps_out_first(b):
    grid = clearance_grid(SCREEN, b.arena, b.route)
    path = plan_route((3.0, 0.2), (0.8, 0.0), 0.1, grid)
    assert path is not None and not grid.free[grid.cell(path[0])]
    assert grid.free[grid.cell(path[1])] and distance(path[0], path[1]) < 0.3


def test_a_red_ball_on_a_leg_blocks_it_one_behind_the_start_does_not(b):
    path = ((1.0, 0.0), (2.0, 0.0), (2.0, 1.0))
    assert path_blocked(path, [(1.5, 0.1)], b.route.blocked_m)
    assert path_blocked(path, [(2.1, 0.5)], b.route.blocked_m)
    assert not path_blocked(path, [(0.85, 0.0)], b.route.blocked_m)  # behind: moving away
    assert not path_blocked(path, [(1.5, 0.6)], b.route.blocked_m)


def test_a_leg_is_straight_when_clear_and_longer_round_a_screen(b):
    a, t = (3.8, 0.0), (0.8, 0.0)
    assert routed_length(a, t, [(3.0, 1.2)], b.arena, b.route) is None  # straight: no route
    round_it = routed_length(a, t, SCREEN, b.arena, b.route)
    assert round_it is not None and round_it > distance(a, t) + 0.3
    assert straight_clear(a, t, [(3.0, 1.2)], b.route.pass_m)
    assert not straight_clear(a, t, SCREEN, b.route.pass_m)


def test_the_route_s_gaps_widen_with_the_pose_s_sigma(b):
    """Cells free with a sure pose are shut when the pose is unsure by 2σ = 10 cm."""
    sure = clearance_grid(SCREEN, b.arena, b.route)
    unsure = clearance_grid(SCREEN, b.arena, b.route, extra_m=0.10)
    assert (unsure.free <= sure.free).all() and unsure.free.sum() < sure.free.sum()
    cx, cy = SCREEN[0]
    for grid, clear in ((sure, b.route.red_clear_m), (unsure, b.route.red_clear_m + 0.10)):
        free = [grid.centre((i, j)) for i, j in zip(*grid.free.nonzero(), strict=True)]
        assert min(math.hypot(x - cx, y - cy) for x, y in free) >= clear
