"""The one home of corral's geometry helpers: angles, segments, poses and camera rays.

Pure math on floats and numpy arrays, shared by perception, the planner, the behaviours
and the simulator (which may import this module and the Frame types, nothing else).
"""

from __future__ import annotations

import heapq
import math
from typing import Any, NamedTuple, overload

import numpy as np

from corral.perception.frame import Intrinsics, Mounting

Point = tuple[float, float]


def wrap(angle: float) -> float:
    """Angle in radians, wrapped to [-pi, pi)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def bearing(a: Point, b: Point) -> float:
    """Direction from a to b, radians counter-clockwise from +x."""
    return math.atan2(b[1] - a[1], b[0] - a[0])


def distance(a: Point, b: Point) -> float:
    """Distance from a to b, m."""
    return math.hypot(b[0] - a[0], b[1] - a[1])


def nearest_on_box(p: Point, half_length: float, half_width: float) -> Point:
    """The point of a box centred on the origin nearest p; p itself when inside.

    The point of a box centred on the origin (the robot body, robot frame) nearest p;
    p itself when inside.
    """
    return (max(-half_length, min(half_length, p[0])), max(-half_width, min(half_width, p[1])))


def segment_offset(p: Point, a: Point, b: Point) -> tuple[float, float]:
    """Where p lies relative to segment a→b: (fraction along it, signed lateral offset).

    Where p lies relative to segment a→b: (fraction t along it, clamped to [0, 1],
    and the signed lateral offset, + to the left of the direction of travel).
    """
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    if length2 == 0.0:
        return 0.0, distance(p, a)
    t = ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2
    t = min(1.0, max(0.0, t))
    cx, cy = a[0] + t * dx, a[1] + t * dy
    side = 1.0 if dx * (p[1] - a[1]) - dy * (p[0] - a[0]) >= 0 else -1.0
    return t, side * math.hypot(p[0] - cx, p[1] - cy)


def segment_distance(p: Point, a: Point, b: Point) -> float:
    """Distance from p to the segment a→b, m."""
    return abs(segment_offset(p, a, b)[1])


@overload
def rotate(p: Point, yaw: float) -> Point: ...
@overload
def rotate(p: tuple[np.ndarray, np.ndarray], yaw: float) -> tuple[np.ndarray, np.ndarray]: ...
def rotate(p: Any, yaw: float) -> Any:
    """Vector ``p`` turned by ``yaw`` counter-clockwise (each part may be a numpy array)."""
    c, s = math.cos(yaw), math.sin(yaw)
    return (c * p[0] - s * p[1], s * p[0] + c * p[1])


def to_frame(p: Point, origin: Point, yaw: float) -> Point:
    """World point p in the frame of a pose (origin, yaw)."""
    dx, dy = p[0] - origin[0], p[1] - origin[1]
    c, s = math.cos(yaw), math.sin(yaw)
    return (c * dx + s * dy, -s * dx + c * dy)


def from_frame(p: Point, origin: Point, yaw: float) -> Point:
    """Point p given in the frame of a pose (origin, yaw), back in the outer frame."""
    c, s = math.cos(yaw), math.sin(yaw)
    return (origin[0] + c * p[0] - s * p[1], origin[1] + s * p[0] + c * p[1])


class Pose2(NamedTuple):
    """A pose in the plane: position (m) and heading (rad, counter-clockwise from +x).

    Also a motion: where a body ends up, given in the frame it started in. A tuple, so
    ``x, y, yaw = pose`` still reads it.
    """

    x: float
    y: float
    yaw: float

    @property
    def xy(self) -> Point:
        """The position alone."""
        return (self.x, self.y)

    def apply(self, p: Point) -> Point:
        """Point ``p``, given in this pose's frame, in the outer frame."""
        return from_frame(p, (self.x, self.y), self.yaw)

    def relative(self, p: Point) -> Point:
        """Outer-frame point ``p`` in this pose's frame."""
        return to_frame(p, (self.x, self.y), self.yaw)

    def compose(self, step: Pose2) -> Pose2:
        """This pose followed by ``step``, given in the axes this pose ends in."""
        x, y = self.apply(step.xy)
        return Pose2(x, y, self.yaw + step.yaw)

    def inverse(self) -> Pose2:
        """The pose that undoes this one: ``p.compose(p.inverse())`` is the identity."""
        x, y = to_frame((0.0, 0.0), (self.x, self.y), self.yaw)
        return Pose2(x, y, -self.yaw)


IDENTITY = Pose2(0.0, 0.0, 0.0)


def grid_path(free: np.ndarray, start: tuple[int, int], goal: Point,
              reach: float) -> list[tuple[int, int]] | None:
    """The shortest 8-connected way through a grid's free cells to near ``goal``, by A*.

    The shortest 8-connected way through the ``free`` cells of a grid from ``start`` to
    any cell within ``reach`` of ``goal`` (all in cells), by A*; None when there is none.
    """
    rows, cols = free.shape
    gx, gy = goal

    def rest(c: tuple[int, int]) -> float:
        return max(0.0, math.hypot(c[0] - gx, c[1] - gy) - reach)

    steps = [(di, dj, math.hypot(di, dj)) for di in (-1, 0, 1) for dj in (-1, 0, 1)
             if di or dj]
    cost = {start: 0.0}
    came: dict[tuple[int, int], tuple[int, int]] = {}
    frontier = [(rest(start), start)]
    while frontier:
        _, cell = heapq.heappop(frontier)
        if math.hypot(cell[0] - gx, cell[1] - gy) <= reach:
            path = [cell]
            while path[-1] in came:
                path.append(came[path[-1]])
            return path[::-1]
        for di, dj, length in steps:
            nxt = (cell[0] + di, cell[1] + dj)
            if not (0 <= nxt[0] < rows and 0 <= nxt[1] < cols) or not free[nxt]:
                continue
            new = cost[cell] + length
            if new < cost.get(nxt, math.inf):
                cost[nxt], came[nxt] = new, cell
                heapq.heappush(frontier, (new + rest(nxt), nxt))
    return None


def line_free(free: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> bool:
    """Every grid cell on the straight line from cell a to cell b is free."""
    n = 2 * max(abs(b[0] - a[0]), abs(b[1] - a[1])) + 1
    i = np.floor(np.linspace(a[0], b[0], n) + 0.5).astype(int)
    j = np.floor(np.linspace(a[1], b[1], n) + 0.5).astype(int)
    return bool(free[i, j].all())


def camera_rotation(pitch_rad: float, roll_rad: float = 0.0) -> np.ndarray:
    """The rotation from camera-optical vectors to the robot frame.

    Rotation taking camera-optical vectors (x right, y down, z forward) to the robot frame
    (x forward, y left, z up): pitched down by ``pitch_rad``, then rolled by ``roll_rad``
    about the robot's x axis (+ lifts the left side).

    The floor's up normal seen from the camera is then (-sin r, -cos p cos r, -sin p cos r),
    which :func:`mounting_from_floor` inverts.
    """
    c, s = math.cos(pitch_rad), math.sin(pitch_rad)
    # optical axis z_c → (c, 0, -s); right x_c → (0, -1, 0); down y_c → (-s, 0, -c)
    pitched = np.array([[0.0, -s, c], [-1.0, 0.0, 0.0], [0.0, -c, -s]])
    if roll_rad == 0.0:
        return pitched
    cr, sr = math.cos(roll_rad), math.sin(roll_rad)
    return np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]]) @ pitched


def floor_normal(pitch_rad: float, roll_rad: float) -> np.ndarray:
    """The floor's unit up normal in the optical frame of a camera so mounted."""
    return camera_rotation(pitch_rad, roll_rad)[2].copy()


def mounting_from_floor(normal_c: np.ndarray) -> tuple[float, float]:
    """The camera's (pitch, roll), rad, from the floor's up normal in the optical frame.

    (pitch, roll) in radians of the camera that sees the floor's up normal ``normal_c``
    (optical frame, unit); the inverse of :func:`floor_normal`.
    """
    n = np.asarray(normal_c, dtype=float)
    roll = math.asin(max(-1.0, min(1.0, -float(n[0]))))
    return math.atan2(-float(n[2]), -float(n[1])), roll


def quaternion_from_matrix(rot: np.ndarray) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a proper rotation matrix (Shepperd's method, stable for every angle)."""
    m = np.asarray(rot, dtype=float)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = s / 4, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = (m[0, 1] + m[1, 0]) / s, s / 4, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4, (m[1, 0] - m[0, 1]) / s
    return (float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def camera_to_robot(points_c: np.ndarray, mount: Mounting) -> np.ndarray:
    """(N, 3) camera-optical points → (N, 3) robot-frame points."""
    rot = camera_rotation(mount.pitch_rad, mount.roll_rad)
    offset = np.array([mount.forward_m, mount.left_m, mount.height_m])
    return np.asarray(points_c, dtype=float) @ rot.T + offset


def robot_to_camera(points_r: np.ndarray, mount: Mounting) -> np.ndarray:
    """(N, 3) robot-frame points → (N, 3) camera-optical points."""
    rot = camera_rotation(mount.pitch_rad, mount.roll_rad)
    offset = np.array([mount.forward_m, mount.left_m, mount.height_m])
    return (np.asarray(points_r, dtype=float) - offset) @ rot


def deproject(intr: Intrinsics, u: np.ndarray, v: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Pixels (u, v) at optical depth z → (N, 3) camera-optical points (pinhole, no distortion)."""
    u, v, z = np.broadcast_arrays(np.asarray(u, float), np.asarray(v, float), np.asarray(z, float))
    return np.stack([(u - intr.cx) * z / intr.fx, (v - intr.cy) * z / intr.fy, z], axis=-1)


def project(intr: Intrinsics, points_c: np.ndarray) -> np.ndarray:
    """(N, 3) camera-optical points → (N, 2) pixels."""
    p = np.asarray(points_c, dtype=float)
    return np.stack([intr.fx * p[:, 0] / p[:, 2] + intr.cx, intr.fy * p[:, 1] / p[:, 2] + intr.cy],
                    axis=-1)


Cov = tuple[tuple[float, ...], ...]  # a pose's covariance (x, y, yaw), row by row


def sigma_toward(cov: Cov | None, direction: Point) -> float:
    """The position's standard deviation along ``direction`` (any length; world frame), m.

    How far, at one σ, the robot may truly be from its pose toward something it keeps off:
    the margin to that thing grows by k times this. 0 without a covariance.
    """
    norm = math.hypot(*direction)
    if cov is None or norm == 0.0:
        return 0.0
    ux, uy = direction[0] / norm, direction[1] / norm
    var = ux * ux * cov[0][0] + 2 * ux * uy * cov[0][1] + uy * uy * cov[1][1]
    return math.sqrt(max(0.0, var))


def sigma_max(cov: Cov | None) -> float:
    """The position's largest standard deviation in any direction (the ellipse's major axis), m."""
    if cov is None:
        return 0.0
    a, b, d = cov[0][0], cov[0][1], cov[1][1]
    return math.sqrt(max(0.0, (a + d) / 2 + math.sqrt(((a - d) / 2) ** 2 + b * b)))


def within_sigmas(cov: Cov, error: Point, k: float) -> bool:
    """True when the position ``error`` lies inside the covariance's k-σ ellipse."""
    a, b, d = cov[0][0], cov[0][1], cov[1][1]
    det = a * d - b * b
    if det <= 0.0:
        return error == (0.0, 0.0)
    ex, ey = error
    return (d * ex * ex - 2 * b * ex * ey + a * ey * ey) / det <= k * k


def ellipse(cov: Cov, k: float) -> tuple[float, float, float]:
    """The position's k-σ ellipse: its half axes (major, minor, m) and the major's angle (rad)."""
    a, b, d = cov[0][0], cov[0][1], cov[1][1]
    mid, half = (a + d) / 2, math.sqrt(((a - d) / 2) ** 2 + b * b)
    return (k * math.sqrt(max(0.0, mid + half)), k * math.sqrt(max(0.0, mid - half)),
            0.5 * math.atan2(2 * b, a - d))
