"""KeepOffWalls: no command drives the body into a wall. The camera cannot see the walls, so
this filter, which the runner applies after the tree, works from Localise's pose; but a
ball the camera sees beyond a believed wall proves the pose wrong there, and that wall is
then not kept off (a drifted pose once held the robot still beside a wall that was not
there, 0.75 m from the basket)."""

from __future__ import annotations

import math

import numpy as np

from behaviours.base import clamp
from behaviours.blackboard import OBSERVATION, POSE
from behaviours.config import ArenaSettings
from perception.observation import Observation
from transport.codec import MotionCommand


def corners(pose: tuple[float, float, float], a: ArenaSettings) -> list[tuple[float, float]]:
    """The body's four corners in the world frame."""
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    hl, hw = a.body_length_m / 2, a.body_width_m / 2
    return [(x + c * u - s * v, y + s * u + c * v) for u in (-hl, hl) for v in (-hw, hw)]


def walls(a: ArenaSettings) -> tuple[tuple[float, float, float], ...]:
    """Each wall as (nx, ny, offset): the arena is where nx·x + ny·y >= offset."""
    return ((1.0, 0.0, 0.0), (-1.0, 0.0, -a.length_m), (0.0, 1.0, -a.width_m / 2),
            (0.0, -1.0, -a.width_m / 2))


def gap(wall: tuple[float, float, float], body: list[tuple[float, float]]) -> float:
    """How far the body's nearest corner (``body``: :func:`corners`) stands off ``wall``
    (one of :func:`walls`) on the arena's side; negative beyond it, m."""
    nx, ny, off = wall
    return min(nx * px + ny * py - off for px, py in body)


def room(pose: tuple[float, float, float], forward: float, left: float,
         a: ArenaSettings) -> float:
    """How far the body can move along the body-frame unit direction (forward, left)
    before a corner comes within the wall margin, by the believed pose, m."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    dx, dy = c * forward - s * left, s * forward + c * left
    out = math.inf
    body = corners(pose, a)
    for wall in walls(a):
        closing = -(wall[0] * dx + wall[1] * dy)
        if closing > 1e-9:
            out = min(out, max(0.0, gap(wall, body) - a.wall_margin_m) / closing)
    return out


def wall_gaps(pose: tuple[float, float, float], a: ArenaSettings, us: np.ndarray,
              vs: np.ndarray) -> np.ndarray:
    """How far the body's nearest corner stands off the walls, by the believed pose, once
    moved to the body-frame offsets (``us`` forward, ``vs`` left) at the same heading, m."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    body = corners(pose, a)
    out = np.full(np.shape(us), np.inf)
    for wall in walls(a):
        nx, ny = wall[:2]
        out = np.minimum(out, gap(wall, body) + nx * (c * us - s * vs) + ny * (s * us + c * vs))
    return out


class KeepOffWalls:
    """A command filter, applied by the runner after the tree: when the body is within the
    margin of a wall, the part of the motion toward it is taken out and the body is eased
    away. The runner never passes STOP through it, so a STOP always reaches the wheels."""

    name = "Keep off the walls"
    reads = (POSE, OBSERVATION)

    def __init__(self, a: ArenaSettings) -> None:
        self.a = a

    def __call__(self, cmd: MotionCommand, values: dict[str, object]) -> MotionCommand:
        pose = values[POSE]
        if pose is None:
            return cmd
        a = self.a
        x, y, yaw = pose  # type: ignore[misc]
        c, s = math.cos(yaw), math.sin(yaw)
        body = corners(pose, a)  # type: ignore[arg-type]
        obs = values.get(OBSERVATION)
        seen = [] if not isinstance(obs, Observation) else [
            ball.xy for ball in (*obs.blue, *obs.red, *obs.green)]
        f, left = cmd.forward, cmd.left
        for wall in walls(a):
            if gap(wall, body) >= a.wall_margin_m:
                continue
            nx, ny, off = wall
            bx, by = c * nx + s * ny, -s * nx + c * ny  # the wall's normal, body frame
            centre_gap = nx * x + ny * y - off
            if any(centre_gap + u * bx + v * by < -a.seen_beyond_m for u, v in seen):
                continue  # a ball stands where the wall would be: the pose is wrong
            toward = f * bx + left * by
            if toward < 0:  # take out the motion toward the wall
                f, left = f - toward * bx, left - toward * by
            f, left = f + a.push_off * bx, left + a.push_off * by  # and ease away
        if (f, left) == (cmd.forward, cmd.left):
            return cmd
        return MotionCommand(clamp(f, 1.0), clamp(left, 1.0), cmd.turn, cmd.roller, cmd.lift)
