"""The geometry of a red-ball dodge: lanes, sides, and the detour's grid search.

All in the robot frame (x forward, y left, m). A *lane* is the strip the body sweeps by
driving straight on; a red ball is in it when it lies nearer than its half width
(:func:`half_width`) to the centre line.
"""

from __future__ import annotations

import math

import numpy as np

from corral.behaviours.algorithms.walls import room, wall_gaps
from corral.behaviours.settings import ArenaSettings, AvoidSettings
from corral.perception.geometry import Point, Pose2, grid_path, line_free

LEFT, RIGHT, SHUT = 1.0, -1.0, 0.0  # the sides of a dodge; SHUT when neither is open


def nearest_in(reds: tuple[Point, ...], avoid: AvoidSettings, band_m: float,
               ahead_m: float | None = None) -> Point | None:
    """The nearest red ball within ``band_m`` of the path ahead, or None.

    Only balls nearer than ``ahead_m`` (default ``trigger_m``) and not yet ``behind_m``
    behind count. Callers pass ``band_m`` to trigger a dodge, ``clear_m`` to end it and
    ``slow_band_m`` to slow the approach.
    """
    reach = avoid.trigger_m if ahead_m is None else ahead_m
    ahead = [p for p in reds if abs(p[1]) < band_m and -avoid.behind_m < p[0] < reach]
    return min(ahead, key=lambda p: p[0], default=None)


def half_width(p: Point, avoid: AvoidSettings) -> float:
    """How far aside red ball ``p`` must be to leave the lane free, m.

    ``clear_m`` ahead of the body; ``flank_m`` (half the body, a ball's radius and a
    margin) beside it, where driving on cannot bring the body any nearer.
    """
    return avoid.flank_m if p[0] < avoid.alongside_m else avoid.clear_m


def lane_free(reds: tuple[Point, ...], avoid: AvoidSettings) -> bool:
    """True when no red ball ahead or beside lies within its half width of the lane."""
    return all(abs(p[1]) >= half_width(p, avoid) for p in reds
               if -avoid.behind_m < p[0] < avoid.trigger_m)


def lane_shift(reds: tuple[Point, ...], side: float,
               avoid: AvoidSettings) -> tuple[float, bool]:
    """How far toward ``side`` the body must move for a free lane, and whether it crosses.

    Returns the shift (m) that passes every red ball ahead by its half width, and
    whether that move sweeps across the front of a red ball nearer than ``near_m`` (the
    body would meet it unless it moved sideways only).
    """
    ahead = [(side * p[1], half_width(p, avoid)) for p in reds
             if -avoid.behind_m < p[0] < avoid.trigger_m]
    shift, moved = 0.0, True
    while moved:  # each ball in the way pushes the lane past it; the shift only grows
        moved = False
        for q, half in ahead:
            if abs(q - shift) < half and q + half > shift:
                shift, moved = q + half, True
    crosses = any(0.0 < p[0] < avoid.near_m and -avoid.band_m < side * p[1] < shift
                  for p in reds)
    return shift, crosses


def beside(reds: tuple[Point, ...], side: float, shift: float, avoid: AvoidSettings) -> bool:
    """True when a red ball alongside the body lies in the sideways sweep toward ``side``.

    Alongside means not yet ``alongside_m`` ahead of the centre: that move would meet
    the ball with the body's flank.
    """
    return any(-avoid.behind_m < p[0] < avoid.alongside_m
               and -avoid.band_m < side * p[1] < shift for p in reds)


def choose_side(reds: tuple[Point, ...], red: Point, avoid: AvoidSettings,
                room_by_side: dict[float, float], blocked: float | None,
                keep: float | None = None) -> float:
    """The side with the shorter way to a free lane: LEFT, RIGHT, or SHUT.

    Args:
        reds: red balls, seen or remembered.
        red: the red ball in the lane; a tie goes away from it.
        avoid: the dodge's settings; a sweep across a near ball's front costs
            ``cross_cost_m`` more.
        room_by_side: how far the body can move each way before the wall margin.
        blocked: the side of the last dodge that did not clear, shut this time.
        keep: the side of a dodge just done, kept while it is open, so that a turn back
            that puts the ball in the lane again does not flip the dodge's side.
    """
    def cost(side: float) -> float:
        shift, crosses = lane_shift(reds, side, avoid)
        shut = side == blocked or shift > room_by_side[side] or beside(reds, side, shift, avoid)
        return shift + (avoid.cross_cost_m if crosses else 0.0) + (math.inf if shut else 0.0)
    if keep and not math.isinf(cost(keep)):
        return keep
    away = RIGHT if red[1] > 0 else LEFT
    side = -away if cost(-away) < cost(away) else away
    return SHUT if math.isinf(cost(side)) else side


def lane_dodge(reds: tuple[Point, ...], avoid: AvoidSettings, arena: ArenaSettings,
               pose: Pose2 | None, blocked: float | None,
               keep: float | None) -> tuple[float, tuple[float, float]]:
    """The side of :func:`choose_side` and the (forward, lateral) profile for the dodge.

    The walls' room comes from the pose (none known: unlimited). The profile is the near
    one (mostly sideways) when the red ball in the lane is nearer than ``near_m``.
    """
    red = nearest_in(reds, avoid, avoid.band_m) or (0.0, 0.0)
    room_by_side = {side: math.inf if pose is None else room(pose, 0.0, side, arena)
                    for side in (LEFT, RIGHT)}
    near = red[0] < avoid.near_m
    return choose_side(reds, red, avoid, room_by_side, blocked, keep), (
        (avoid.near_forward, avoid.near_lateral) if near
        else (avoid.far_forward, avoid.far_lateral))


def detour(reds: tuple[Point, ...], target: Point, reach_m: float, avoid: AvoidSettings,
           arena: ArenaSettings, pose: Pose2) -> Point | None:
    """Where to dodge to when both lanes are shut (robot frame), or None if nowhere.

    The point is the farthest one, in a straight line from here, of the shortest grid
    way to within ``reach_m`` of ``target``. On that way the body (at this heading) keeps
    each red ball's centre ``detour_ahead_m`` ahead or behind or ``detour_lateral_m``
    aside, and the walls the margin by the pose.
    """
    g, ext = avoid.detour_grid_m, avoid.detour_extent_m
    i0 = math.floor((min(0.0, target[0]) - ext) / g)
    i1 = math.ceil((max(0.0, target[0]) + ext) / g)
    j0 = math.floor((min(0.0, target[1]) - ext) / g)
    j1 = math.ceil((max(0.0, target[1]) + ext) / g)
    us, vs = np.meshgrid(np.arange(i0, i1 + 1) * g, np.arange(j0, j1 + 1) * g, indexing="ij")
    gaps = wall_gaps(pose, arena, us, vs)
    free = gaps >= min(arena.wall_margin_m, float(gaps[-i0, -j0]) - 1e-3)
    for px, py in reds:
        ax, ay = avoid.detour_ahead_m, avoid.detour_lateral_m
        if abs(px) < ax and abs(py) < ay:  # already nearer: the way only goes no nearer
            if abs(px) / ax > abs(py) / ay:
                ax = abs(px) - 1e-3
            else:
                ay = abs(py) - 1e-3
        free &= ~((np.abs(us - px) < ax) & (np.abs(vs - py) < ay))
    start = (-i0, -j0)
    free[start] = True
    path = grid_path(free, start, (target[0] / g - i0, target[1] / g - j0), reach_m / g)
    if path is None or len(path) < 2:
        return None
    corner = next((c for c in reversed(path[1:]) if line_free(free, start, c)), path[1])
    return ((corner[0] + i0) * g, (corner[1] + j0) * g)
