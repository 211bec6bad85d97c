"""Routes around the red balls remembered: a clearance grid of the arena, A*, waypoints.

All in the world frame (x from the basket wall along the arena, y left, m). The robot's
centre may stand where it keeps ``red_clear_m`` from every red ball's centre and
``wall_clear_m`` from every wall; a route is the shortest 8-connected way through those
cells (A*, :func:`corral.perception.geometry.grid_path`), cut to the fewest straight legs
whose lines stay in free cells. A leg whose straight line passes every red ball by
``pass_m`` needs no route: the reflexes drive it, as tuned.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from corral.behaviours.settings import ArenaSettings, RouteSettings
from corral.perception.geometry import (
    Point,
    Pose2,
    distance,
    grid_path,
    line_free,
    segment_distance,
)


@dataclass(frozen=True)
class Route:
    """The leg being driven (``/mission/route``): what FollowRoute committed to."""

    leg: str  # the leg's tag ("1", "home", "fetch"); another leg starts afresh
    points: tuple[Point, ...] = ()  # the waypoints still to drive, world frame
    target: Point | None = None  # where the leg goes, as it was when the route was planned
    replans: int = 0  # how often this leg's route was planned
    forced: bool = False  # the progress guard saw the leg stall: follow the route to its end
    keep_out: tuple[Point, ...] = ()  # where the leg stalled, kept clear by the next route
    stalls: int = 0  # how often the progress guard fired on this leg
    handed: bool = False  # left to the reflexes (until the guard forces it or the target moves)


@dataclass(frozen=True)
class Grid:
    """Which cells the robot's centre may stand on; cell (i, j) is centred on ``centre``."""

    free: np.ndarray
    cell_m: float
    y0: float  # the world y of the grid's edge (the right-hand wall)

    def cell(self, p: Point) -> tuple[int, int]:
        """The cell holding world point ``p``, clipped to the grid."""
        i = min(self.free.shape[0] - 1, max(0, int(p[0] / self.cell_m)))
        j = min(self.free.shape[1] - 1, max(0, int((p[1] - self.y0) / self.cell_m)))
        return i, j

    def fractional(self, p: Point) -> Point:
        """``p`` in cell units, measured like the cells' indices (centres at k + 0)."""
        return p[0] / self.cell_m - 0.5, (p[1] - self.y0) / self.cell_m - 0.5

    def centre(self, c: tuple[int, int]) -> Point:
        """The world point at the middle of cell ``c``."""
        return (c[0] + 0.5) * self.cell_m, self.y0 + (c[1] + 0.5) * self.cell_m


def clearance_grid(reds: Sequence[Point], arena: ArenaSettings, route: RouteSettings,
                   keep_out: Sequence[Point] = (), extra_m: float = 0.0,
                   balls: Sequence[tuple[Point, float]] = ()) -> Grid:
    """The cells ``wall_clear_m`` off the walls, ``red_clear_m`` off every red ball.

    ``keep_out``: places a stalled leg could not get past (the progress guard's), kept
    ``guard_keep_out_m`` clear too. ``extra_m`` widens the walls' and red balls' gaps (the
    pose's uncertainty: MarginSettings). ``balls``: other balls to keep off, each with its
    own clearance (blue balls not being taken in: the model's σ widens theirs).
    """
    g = route.grid_m
    nx, ny = max(1, round(arena.length_m / g)), max(1, round(arena.width_m / g))
    y0 = -arena.width_m / 2
    xs, ys = np.meshgrid((np.arange(nx) + 0.5) * g, y0 + (np.arange(ny) + 0.5) * g,
                         indexing="ij")
    walls = np.minimum(np.minimum(xs, arena.length_m - xs), np.minimum(ys - y0, -y0 - ys))
    free = walls >= route.wall_clear_m + extra_m
    for (px, py), r in [*((p, route.red_clear_m + extra_m) for p in reds),
                        *((p, route.guard_keep_out_m) for p in keep_out), *balls]:
        free &= np.hypot(xs - px, ys - py) >= r
    return Grid(free, g, y0)


def straight_clear(a: Point, b: Point, reds: Sequence[Point], clear_m: float) -> bool:
    """True when the segment a→b passes every red ball's centre by ``clear_m`` or more."""
    return all(segment_distance(p, a, b) >= clear_m for p in reds)


def short_of(a: Point, b: Point, by_m: float) -> Point:
    """The point on a→b that stops ``by_m`` short of b (a itself when nearer)."""
    d = distance(a, b)
    if d <= by_m:
        return a
    k = (d - by_m) / d
    return a[0] + k * (b[0] - a[0]), a[1] + k * (b[1] - a[1])


def plan_route(start: Point, target: Point, reach_m: float, grid: Grid
               ) -> tuple[Point, ...] | None:
    """The waypoints from ``start`` to within ``reach_m`` of ``target``, or None if none.

    The first waypoint is ``start``. A start inside the kept-clear zone (a red ball seen
    late, a wall beside a ball) first steps straight to the nearest free cell.
    """
    if distance(start, target) <= reach_m:
        return (start,)
    free = grid.free
    if not free.any():
        return None
    first = grid.cell(start)
    head: list[Point] = [start]
    if not free[first]:
        cells = np.argwhere(free)
        s = grid.fractional(start)
        k = int(np.argmin(np.hypot(cells[:, 0] - s[0], cells[:, 1] - s[1])))
        first = (int(cells[k, 0]), int(cells[k, 1]))
        head.append(grid.centre(first))
    path = grid_path(free, first, grid.fractional(target), reach_m / grid.cell_m)
    if path is None:
        return None
    corners, at = [], 0
    while at < len(path) - 1:  # the farthest cell still in a straight free line, each time
        nxt = next(k for k in range(len(path) - 1, at, -1)
                   if k == at + 1 or line_free(free, path[at], path[k]))
        corners.append(path[nxt])
        at = nxt
    return (*head, *(grid.centre(c) for c in corners))


def path_length(points: Sequence[Point]) -> float:
    """The length of the polyline through ``points``, m."""
    return sum(distance(a, b) for a, b in zip(points, points[1:], strict=False))


def path_blocked(points: Sequence[Point], reds: Sequence[Point], blocked_m: float) -> bool:
    """True when a red ball lies nearer than ``blocked_m`` to a leg of the path.

    The first leg starts where the robot is: a red ball it stands near already (the
    route steps away from it) does not block that leg unless it is ahead along it.
    """
    for k, (a, b) in enumerate(zip(points, points[1:], strict=False)):
        for p in reds:
            if segment_distance(p, a, b) >= blocked_m:
                continue
            if k == 0 and distance(p, a) < blocked_m and \
                    (p[0] - a[0]) * (b[0] - a[0]) + (p[1] - a[1]) * (b[1] - a[1]) <= 0.0:
                continue  # behind the start of the leg, moving away from it
            return True
    return False


def routed_length(start: Point, target: Point, reds: Sequence[Point], arena: ArenaSettings,
                  route: RouteSettings) -> float | None:
    """How far the robot drives from ``start`` to ``target`` round the red balls, m.

    None when the straight line passes every red ball by ``pass_m`` (the reflexes drive
    it, as the order's dodge model costs it) or when no route exists; else, as the
    follower drives it, the route to ``approach_m`` short of the target and the rest.
    """
    if straight_clear(start, short_of(start, target, route.approach_m), reds, route.pass_m):
        return None
    path = plan_route(start, target, route.approach_m, clearance_grid(reds, arena, route))
    return None if path is None else path_length(path) + distance(path[-1], target)


def survey_routes(arena: ArenaSettings, route: RouteSettings, start: Pose2
                  ) -> Callable[[Point, Point, list[Point]], float | None]:
    """:func:`routed_length` for the order planner, whose points are in the survey's frame."""
    def routed(a: Point, b: Point, reds: list[Point]) -> float | None:
        return routed_length(start.apply(a), start.apply(b), [start.apply(r) for r in reds],
                             arena, route)
    return routed
