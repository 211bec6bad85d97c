"""How far the robot's body stands off the arena's walls, by a believed pose.

The camera cannot see the walls, so everything here works from Localise's pose: the
body's corners, each wall's gap, and the room left to move in a body-frame direction.
"""

from __future__ import annotations

import math

import numpy as np

from corral.behaviours.settings import ArenaSettings
from corral.perception.geometry import Point, Pose2, rotate

Wall = tuple[float, float, float]


def corners(pose: Pose2, arena: ArenaSettings) -> list[Point]:
    """The body's four corners in the world frame."""
    hl, hw = arena.body_length_m / 2, arena.body_width_m / 2
    return [pose.apply((u, v)) for u in (-hl, hl) for v in (-hw, hw)]


def walls(arena: ArenaSettings) -> tuple[Wall, ...]:
    """Each wall as (nx, ny, offset): the arena is where nx·x + ny·y >= offset."""
    return ((1.0, 0.0, 0.0), (-1.0, 0.0, -arena.length_m), (0.0, 1.0, -arena.width_m / 2),
            (0.0, -1.0, -arena.width_m / 2))


def gap(wall: Wall, body: list[Point]) -> float:
    """How far the body's nearest corner stands off ``wall`` on the arena's side, m.

    ``body`` is :func:`corners`' list; the gap is negative beyond the wall.
    """
    nx, ny, off = wall
    return min(nx * px + ny * py - off for px, py in body)


def room(pose: Pose2, forward: float, left: float, arena: ArenaSettings) -> float:
    """How far the body can move along a body-frame unit direction, m.

    It moves until a corner comes within the wall margin, by the believed pose.
    """
    dx, dy = rotate((forward, left), pose.yaw)
    out = math.inf
    body = corners(pose, arena)
    for wall in walls(arena):
        closing = -(wall[0] * dx + wall[1] * dy)
        if closing > 1e-9:
            out = min(out, max(0.0, gap(wall, body) - arena.wall_margin_m) / closing)
    return out


def wall_gaps(pose: Pose2, arena: ArenaSettings, us: np.ndarray, vs: np.ndarray) -> np.ndarray:
    """The body's gap to the nearest wall once moved to body-frame offsets, m.

    ``us`` (forward) and ``vs`` (left) are arrays of offsets; the heading stays.
    """
    body = corners(pose, arena)
    wx, wy = rotate((us, vs), pose.yaw)
    out = np.full(np.shape(us), np.inf)
    for wall in walls(arena):
        nx, ny = wall[:2]
        out = np.minimum(out, gap(wall, body) + nx * wx + ny * wy)
    return out
