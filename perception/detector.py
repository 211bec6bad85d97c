"""The ball detector: colour blobs first, depth only where a blob is.

Finding balls in colour (optionally at reduced resolution) and then reading depth in a
small window around each blob costs a fraction of aligning the whole depth image first
(docs/realsense.md: 12-16 ms for ``rs.align`` alone at 1280×720). When depth has its own imager,
the blob's pixel is carried into the depth image with the colour→depth extrinsics, at the
range its pixel size suggests, then once more at the measured range.

Every detection is checked against physics: the range gates, the blue roller gate, and the
ball's image size against the size its depth implies. A blue blob much larger than that is
two balls in line, the near one hiding the far one.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from perception.frame import CameraSettings, Frame, Intrinsics, Mounting
from perception.geometry import camera_to_robot
from perception.observation import COLORS, Ball, Observation


@dataclass(frozen=True)
class HsvRange:
    """OpenCV HSV bounds (H 0-180, S and V 0-255); h_min > h_max wraps through 180 (red)."""

    h_min: int = field(metadata={"range": (0, 180)})
    h_max: int = field(metadata={"range": (0, 180)})
    s_min: int = field(metadata={"range": (0, 255)})
    s_max: int = field(metadata={"range": (0, 255)})
    v_min: int = field(metadata={"range": (0, 255)})
    v_max: int = field(metadata={"range": (0, 255)})

    def mask(self, hsv: np.ndarray) -> np.ndarray:
        lo = (self.s_min, self.v_min)
        hi = (self.s_max, self.v_max)
        if self.h_min <= self.h_max:
            return cv2.inRange(hsv, (self.h_min, *lo), (self.h_max, *hi))
        return cv2.inRange(hsv, (self.h_min, *lo), (180, *hi)) | cv2.inRange(
            hsv, (0, *lo), (self.h_max, *hi))


@dataclass(frozen=True)
class DetectorSettings:
    """Thresholds and gates of the detector (config key ``detector``)."""

    blue: HsvRange
    red: HsvRange
    green: HsvRange
    ball_diameter_m: float = field(metadata={"range": (0.01, 1.0)})
    downscale: int = field(metadata={"range": (1, 8)})
    morph_kernel_px: int = field(metadata={"range": (0, 15)})
    min_radius_px: float = field(metadata={"range": (0.0, 100.0)})
    min_range_m: float = field(metadata={"range": (0.0, 10.0)})
    max_range_m: float = field(metadata={"range": (0.1, 20.0)})
    blue_min_range_m: float = field(metadata={"range": (0.0, 5.0)})
    depth_window: float = field(metadata={"range": (0.1, 1.0)})
    min_depth_pixels: int = field(metadata={"range": (1, 1000)})
    min_size_ratio: float = field(metadata={"range": (0.0, 1.0)})
    max_size_ratio: float = field(metadata={"range": (1.0, 10.0)})
    hidden_ratio: float = field(metadata={"range": (1.0, 10.0)})
    floor_tolerance_m: float = field(metadata={"range": (0.0, 10.0)})


class BadFrame(ValueError):
    """A frame that cannot be read (wrong shape or type): it is dropped, not detected."""


def check_frame(frame: Frame) -> None:
    """Raise BadFrame unless colour is H×W×3 uint8 and depth a non-empty 2-D uint16 image
    of the size its intrinsics say."""
    color, depth = frame.color, frame.depth
    c, d = frame.intrinsics, frame.depth_intrinsics or frame.intrinsics
    for intr in (c, d):
        values = (intr.fx, intr.fy, intr.cx, intr.cy)
        if intr.width < 2 or intr.height < 2 or not all(math.isfinite(v) for v in values) \
                or intr.fx <= 0 or intr.fy <= 0:
            raise BadFrame(f"intrinsics must be finite with a positive size and focal length, "
                           f"got {intr}")
    if not isinstance(color, np.ndarray) or color.dtype != np.uint8 or color.ndim != 3 or \
            color.shape != (c.height, c.width, 3):
        raise BadFrame(f"colour must be {c.height}×{c.width}×3 uint8, got "
                       f"{getattr(color, 'shape', None)} {getattr(color, 'dtype', None)}")
    if not isinstance(depth, np.ndarray) or depth.dtype != np.uint16 or \
            depth.shape != (d.height, d.width):
        raise BadFrame(f"depth must be {d.height}×{d.width} uint16, got "
                       f"{getattr(depth, 'shape', None)} {getattr(depth, 'dtype', None)}")
    if not (math.isfinite(frame.depth_scale_m) and frame.depth_scale_m > 0):
        raise BadFrame(f"depth scale must be a positive number, got {frame.depth_scale_m}")
    if frame.depth_from_color is not None and not np.all(np.isfinite(frame.depth_from_color)):
        raise BadFrame("colour-to-depth extrinsics are not finite")


@functools.lru_cache(maxsize=256)
def _median_offset2(hw: int) -> float:
    """Median squared pixel distance from the centre of a (2hw+1)² window."""
    i = np.arange(-hw, hw + 1)
    return float(np.median(i[:, None] ** 2 + i[None, :] ** 2))


@dataclass(frozen=True)
class Blob:
    """One colour blob in full-resolution colour pixels."""

    u: float
    v: float
    radius: float
    bottom: float


class Detector:
    """Frame → Observation, with the camera mounting from the settings."""

    def __init__(self, s: DetectorSettings, camera: CameraSettings) -> None:
        self.s = s
        self.mount: Mounting = camera.mounting
        self.radius = s.ball_diameter_m / 2
        k = s.morph_kernel_px
        self.kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k)) if k > 1 else None

    def downscaled(self, color: np.ndarray) -> np.ndarray:
        """The colour image at the 1/downscale resolution masks are made at."""
        f = self.s.downscale
        return color if f == 1 else cv2.resize(
            color, (color.shape[1] // f, color.shape[0] // f), interpolation=cv2.INTER_NEAREST)

    def opened(self, mask: np.ndarray) -> np.ndarray:
        """The mask without speckle (the opening), as blobs are found in it."""
        return mask if self.kernel is None else cv2.morphologyEx(mask, cv2.MORPH_OPEN,
                                                                 self.kernel)

    def mask_blobs(self, mask: np.ndarray) -> list[tuple[Blob, np.ndarray, float]]:
        """The blobs of a downscaled, opened mask: each in full-resolution pixels, with its
        contour and its enclosing radius in mask pixels."""
        f = self.s.downscale
        contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        found = []
        for c in contours:
            _, r = cv2.minEnclosingCircle(c)
            radius = (r + 0.5) * f  # the circle passes through pixel centres
            m = cv2.moments(c)
            if radius >= self.s.min_radius_px and m["m00"] > 0:
                # the area centroid is sub-pixel even on a coarse mask
                u, v = m["m10"] / m["m00"], m["m01"] / m["m00"]
                bottom = (float(c[:, 0, 1].max()) + 1) * f - 0.5
                found.append((Blob((u + 0.5) * f - 0.5, (v + 0.5) * f - 0.5, radius, bottom),
                              c, r))
        return found

    def blobs(self, color: np.ndarray) -> dict[str, list[Blob]]:
        """Colour blobs per ball colour, found at 1/downscale resolution."""
        hsv = cv2.cvtColor(self.downscaled(color), cv2.COLOR_BGR2HSV)
        return {name: [b for b, _, _ in self.mask_blobs(self.opened(
            getattr(self.s, name).mask(hsv)))] for name in COLORS}

    def _window_depth(self, frame: Frame, u: float, v: float, radius: float,
                      intr: Intrinsics) -> float | None:
        """Depth in metres of the ball's nearest point, from the valid pixels of a square
        inside its image (radius in this image's pixels).

        The median of the window sees the sphere's surface a little behind its nearest point;
        that offset follows from where the valid pixels lie, and is taken off."""
        hw = max(1, int(self.s.depth_window * radius / math.sqrt(2)))
        ui, vi = int(round(u)), int(round(v))
        if not (0 <= ui < intr.width and 0 <= vi < intr.height):
            return None
        win = frame.depth[max(0, vi - hw):vi + hw + 1, max(0, ui - hw):ui + hw + 1]
        valid = win[win > 0]
        if valid.size < self.s.min_depth_pixels:
            return None
        q = min(1.0, _median_offset2(hw) / (radius * radius))
        behind = self.radius * (1 - math.sqrt(1 - q))
        return float(np.median(valid)) * frame.depth_scale_m - behind

    def surface_depth(self, frame: Frame, u: float, v: float, radius: float) -> float | None:
        """Optical depth (colour camera) of the ball surface seen at colour pixel (u, v)."""
        c = frame.intrinsics
        if frame.depth_intrinsics is None:
            return self._window_depth(frame, u, v, radius, c)
        d = frame.depth_intrinsics
        m = frame.depth_from_color
        assert m is not None
        ray = np.array([(u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0])
        z = c.fx * self.radius / max(radius, 1e-6)  # first guess: the range its size implies
        for _ in range(2):
            p = m[:3, :3] @ (ray * z) + m[:3, 3]
            ud, vd = d.fx * p[0] / p[2] + d.cx, d.fy * p[1] / p[2] + d.cy
            zd = self._window_depth(frame, ud, vd, radius * d.fx / c.fx, d)
            if zd is None:
                return None
            z = (zd - m[2, 3]) / float((m[:3, :3] @ ray)[2])  # along the colour ray
        return z

    def locate(self, frame: Frame, u: float, v: float, radius: float
               ) -> tuple[np.ndarray, float, float] | None:
        """(centre in the camera frame, surface depth, size ratio) of a ball at (u, v)."""
        z = self.surface_depth(frame, u, v, radius)
        if z is None:
            return None
        c = frame.intrinsics
        ray = np.array([(u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0])
        unit = ray / np.linalg.norm(ray)
        centre = ray * z + unit * self.radius
        dist = float(np.linalg.norm(centre))
        cos_t = float(unit[2])
        alpha = math.asin(min(1.0, self.radius / dist))
        expected = c.fx * math.tan(alpha) / (cos_t * cos_t)  # radial half-axis of the image
        return centre, z, radius / expected

    def on_floor(self, z: float) -> bool:
        """A ball lies on the floor: its centre is one radius above it. Posters, clothes and
        whatever is seen over the walls are not."""
        return abs(z - self.radius) <= self.s.floor_tolerance_m

    def detect(self, frame: Frame) -> Observation:
        """Raises BadFrame for a frame that cannot be read (see :func:`check_frame`)."""
        check_frame(frame)
        s = self.s
        found: dict[str, list[Ball]] = {}
        hidden: int | None = None
        for name, blobs in self.blobs(frame.color).items():
            balls: list[tuple[Ball, bool]] = []
            for b in blobs:
                located = self.locate(frame, b.u, b.v, b.radius)
                if located is None:
                    continue
                centre, z, ratio = located
                two = name == "blue" and s.hidden_ratio < ratio <= s.max_size_ratio
                if two:  # the near ball is the blob's lower end
                    near_r = b.radius / ratio
                    located = self.locate(frame, b.u, b.bottom - near_r, near_r)
                    if located is None:
                        continue
                    centre, z, _ = located
                elif not s.min_size_ratio <= ratio <= s.max_size_ratio:
                    continue
                if not s.min_range_m <= z <= s.max_range_m:
                    continue
                if name == "blue" and z < s.blue_min_range_m:
                    continue
                x, y, z = camera_to_robot(centre[None, :], self.mount)[0]
                if not self.on_floor(float(z)):
                    continue
                balls.append((Ball(float(x), float(y), float(np.linalg.norm(centre)), b.radius),
                              two))
            balls.sort(key=lambda t: t[0].range)
            found[name] = [ball for ball, _ in balls]
            if name == "blue":
                hidden = next((i for i, (_, two) in enumerate(balls) if two), None)
        return Observation(stamp=frame.stamp, blue=tuple(found["blue"]), red=tuple(found["red"]),
                           green=tuple(found["green"]), blue_hidden_behind=hidden,
                           frame=frame.number)
