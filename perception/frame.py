"""The Frame every frame source gives, and the camera settings that describe it."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class CameraSettings:
    """Stream format, intrinsics and mounting of the RGB-D camera (config key ``camera``)."""

    width: int = field(metadata={"range": (64, 4096)})
    height: int = field(metadata={"range": (48, 4096)})
    fps: int = field(metadata={"range": (1, 120)})
    fx: float = field(metadata={"range": (1.0, 1e5)})
    fy: float = field(metadata={"range": (1.0, 1e5)})
    cx: float = field(metadata={"range": (0.0, 4096.0)})
    cy: float = field(metadata={"range": (0.0, 4096.0)})
    depth_scale_m: float = field(metadata={"range": (1e-5, 0.1)})
    mount_forward_m: float = field(metadata={"range": (-1.0, 1.0)})
    mount_left_m: float = field(metadata={"range": (-1.0, 1.0)})
    mount_height_m: float = field(metadata={"range": (0.02, 2.0)})
    pitch_deg: float = field(metadata={"range": (-10.0, 80.0)})
    roll_deg: float = field(metadata={"range": (-30.0, 30.0)})

    @property
    def intrinsics(self) -> Intrinsics:
        """The configured intrinsics of the colour stream."""
        return Intrinsics(self.width, self.height, self.fx, self.fy, self.cx, self.cy)

    @property
    def mounting(self) -> Mounting:
        """The configured mounting, in radians."""
        return Mounting(
            self.mount_forward_m, self.mount_left_m, self.mount_height_m,
            math.radians(self.pitch_deg), math.radians(self.roll_deg),
        )


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics of one image, in pixels; no distortion is modelled."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float


@dataclass(frozen=True)
class Mounting:
    """Where the camera sits on the robot: offsets (m), pitch and roll (rad).

    Where the camera sits on the robot: offsets in metres; pitch (down) and roll (about
    the robot's forward axis, + lifts the camera's left side, REP 103) in radians.
    """

    forward_m: float
    left_m: float
    height_m: float
    pitch_rad: float
    roll_rad: float = 0.0


@dataclass(frozen=True, eq=False)
class Frame:
    """One RGB-D frame: BGR colour, raw Z16 depth and what is needed to read it.

    ``depth`` may have its own resolution and intrinsics (``depth_intrinsics``) with the
    colour→depth extrinsics in ``depth_from_color`` (4×4); when depth is already aligned to
    colour both are None.
    """

    color: np.ndarray
    depth: np.ndarray
    intrinsics: Intrinsics
    depth_scale_m: float
    stamp: float
    number: int
    depth_intrinsics: Intrinsics | None = None
    depth_from_color: np.ndarray | None = None
