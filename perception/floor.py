"""The floor as the camera sees it in depth: the camera's pitch, roll and height, fitted.

A bracket is never within a degree of its drawing and the chassis pitches when it brakes,
so a ball placed through the configured mounting lands centimetres off, and beyond 2 m
the floor-plane check throws it away. The floor itself is in nearly every frame: a sparse
grid of depth pixels in the lower image, a RANSAC plane among them near the configured
one (walls and balls are outliers), refined by least squares over its inliers and
smoothed over frames. The plane gives the camera's pitch, roll and height exactly (yaw
and the forward/left offsets are not seen in the floor and stay as configured). Until
enough floor has been seen, the configured mounting stands.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from corral.perception.frame import Frame, Intrinsics, Mounting
from corral.perception.geometry import deproject, floor_normal, mounting_from_floor


@dataclass(frozen=True)
class FloorSettings:
    """The floor fit (config key ``detector.floor``)."""

    enabled: bool
    grid_cols: int = field(metadata={"range": (3, 200)})
    grid_rows: int = field(metadata={"range": (2, 200)})
    top_row: float = field(metadata={"range": (0.0, 0.95)})
    min_range_m: float = field(metadata={"range": (0.05, 10.0)})
    max_range_m: float = field(metadata={"range": (0.1, 20.0)})
    inlier_m: float = field(metadata={"range": (0.001, 0.5)})
    iterations: int = field(metadata={"range": (1, 1000)})
    min_inliers: int = field(metadata={"range": (3, 10000)})
    max_tilt_deg: float = field(metadata={"range": (0.1, 45.0)})
    max_height_error_m: float = field(metadata={"range": (0.001, 1.0)})
    smoothing: float = field(metadata={"range": (0.01, 1.0)})
    every_frames: int = field(metadata={"range": (1, 1000)})


Source = Literal["configured", "fitted", "held"]


@dataclass(frozen=True)
class FloorEstimate:
    """The camera's pitch, roll and height over the floor, and where they came from.

    The camera's pitch and roll (rad) and height (m) over the floor, and where they came
    from: ``fitted`` this frame, ``held`` from earlier frames (too little floor now), or
    ``configured`` (no floor seen yet).
    """

    pitch_rad: float
    roll_rad: float
    height_m: float
    source: Source
    inliers: int = 0

    def mounting(self, base: Mounting) -> Mounting:
        """``base`` with this estimate's pitch, roll and height."""
        return dataclasses.replace(base, pitch_rad=self.pitch_rad, roll_rad=self.roll_rad,
                                   height_m=self.height_m)

    def summary(self) -> dict[str, object]:
        """Compact form for tick logs, in degrees and metres."""
        return {"pitch_deg": round(math.degrees(self.pitch_rad), 3),
                "roll_deg": round(math.degrees(self.roll_rad), 3),
                "height_m": round(self.height_m, 4), "source": self.source,
                "inliers": self.inliers}


def configured(mount: Mounting) -> FloorEstimate:
    """The estimate before any fit: the configured mounting."""
    return FloorEstimate(mount.pitch_rad, mount.roll_rad, mount.height_m, "configured")


def sample_grid(width: int, height: int, settings: FloorSettings) -> tuple[np.ndarray, np.ndarray]:
    """The pixel columns and rows (int arrays, one per grid point) sampled for the fit."""
    us = np.linspace(0.04 * (width - 1), 0.96 * (width - 1), settings.grid_cols)
    vs = np.linspace(settings.top_row * (height - 1), 0.98 * (height - 1), settings.grid_rows)
    uu, vv = np.meshgrid(np.round(us).astype(int), np.round(vs).astype(int))
    return uu.ravel(), vv.ravel()


def grid_points(intr: Intrinsics, u: np.ndarray, v: np.ndarray, z: np.ndarray,
                settings: FloorSettings) -> np.ndarray:
    """(N, 3) optical-frame points of the grid pixels at their depths, within range.

    (N, 3) optical-frame points of the grid pixels (u, v) at depths z (m) within the
    fit's range.
    """
    ok = (z >= settings.min_range_m) & (z <= settings.max_range_m)
    return deproject(intr, u[ok], v[ok], z[ok])


def frame_points(frame: Frame, settings: FloorSettings) -> np.ndarray:
    """(N, 3) points of the sampled grid in the colour camera's optical frame, m."""
    intr = frame.depth_intrinsics or frame.intrinsics
    u, v = sample_grid(intr.width, intr.height, settings)
    depth_m = frame.depth[v, u].astype(float) * frame.depth_scale_m
    points = grid_points(intr, u, v, depth_m, settings)
    m = frame.depth_from_color
    if m is not None:  # depth camera → colour camera: the inverse of colour → depth
        points = (points - m[:3, 3]) @ m[:3, :3]
    return points


def fit_plane(points: np.ndarray, prior: FloorEstimate, settings: FloorSettings,
              rng: np.random.Generator) -> tuple[np.ndarray, float, int] | None:
    """The floor among ``points`` (optical frame), or None when no plane near ``prior`` holds.

    The floor among ``points`` (optical frame): (unit up normal, camera height, inliers),
    or None when no plane near ``prior`` holds ``min_inliers`` of them.

    RANSAC over random triples; a candidate whose normal is more than ``max_tilt_deg`` off
    the prior's, or whose height is more than ``max_height_error_m`` off, is not the floor
    (a wall, a ball's side). The best is refined by least squares on its inliers.
    """
    n = len(points)
    if n < max(3, settings.min_inliers):
        return None
    prior_n = floor_normal(prior.pitch_rad, prior.roll_rad)
    picks = rng.integers(0, n, size=(settings.iterations, 3))
    a, b, c = points[picks[:, 0]], points[picks[:, 1]], points[picks[:, 2]]
    normals = np.cross(b - a, c - a)
    length = np.linalg.norm(normals, axis=1)
    good = length > 1e-9
    normals = normals[good] / length[good, None]
    normals *= np.sign(normals @ prior_n)[:, None]  # up, as the prior's
    heights = -np.einsum("ij,ij->i", normals, a[good])
    plausible = (normals @ prior_n >= math.cos(math.radians(settings.max_tilt_deg))) & \
        (np.abs(heights - prior.height_m) <= settings.max_height_error_m)
    if not plausible.any():
        return None
    normals, heights = normals[plausible], heights[plausible]
    residual = np.abs(points @ normals.T + heights[None, :])  # (points, candidates)
    counts = (residual <= settings.inlier_m).sum(axis=0)
    best = int(np.argmax(counts))
    inliers = residual[:, best] <= settings.inlier_m
    if int(inliers.sum()) < settings.min_inliers:
        return None
    on = points[inliers]
    centroid = on.mean(axis=0)
    normal = np.linalg.svd(on - centroid, full_matrices=False)[2][2]
    normal = normal if normal @ prior_n > 0 else -normal
    return normal, float(-normal @ centroid), int(inliers.sum())


class FloorTracker:
    """The floor over frames: fits smoothed, the last estimate held when too little is seen.

    The floor over frames: each good fit pulls the estimate ``smoothing`` of the way to
    it; a frame with too little floor holds the last estimate.
    """

    def __init__(self, settings: FloorSettings, mount: Mounting) -> None:
        self.settings = settings
        self.prior = configured(mount)
        self.estimate = self.prior
        self.rng = np.random.default_rng(0)  # the same frames give the same fit
        self.frames = 0

    def due(self) -> bool:
        """Whether this frame is one to fit on (every ``every_frames``); counts the frame."""
        self.frames += 1
        return self.settings.enabled and (self.frames - 1) % self.settings.every_frames == 0

    def update(self, points: np.ndarray) -> FloorEstimate:
        """The estimate after the floor seen in ``points`` (optical frame, m)."""
        if not self.settings.enabled:
            return self.estimate
        fit = fit_plane(points, self.prior, self.settings, self.rng)
        if fit is None:
            if self.estimate.source == "fitted":
                self.estimate = dataclasses.replace(self.estimate, source="held", inliers=0)
            return self.estimate
        normal, height, inliers = fit
        pitch, roll = mounting_from_floor(normal)
        old = self.estimate
        k = 1.0 if old.source == "configured" else self.settings.smoothing
        self.estimate = FloorEstimate(old.pitch_rad + k * (pitch - old.pitch_rad),
                                      old.roll_rad + k * (roll - old.roll_rad),
                                      old.height_m + k * (height - old.height_m),
                                      "fitted", inliers)
        return self.estimate
