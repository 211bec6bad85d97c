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

import dataclasses
import functools
import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from corral.perception.floor import FloorSettings, FloorTracker, frame_points
from corral.perception.frame import CameraSettings, Frame, Intrinsics, Mounting
from corral.perception.geometry import camera_to_robot
from corral.perception.observation import COLORS, Ball, Observation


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
        """The pixels of ``hsv`` inside this range, as a 0/255 mask."""
        lo = (self.s_min, self.v_min)
        hi = (self.s_max, self.v_max)
        if self.h_min <= self.h_max:
            return cv2.inRange(hsv, (self.h_min, *lo), (self.h_max, *hi))
        return cv2.bitwise_or(cv2.inRange(hsv, (self.h_min, *lo), (180, *hi)),
                              cv2.inRange(hsv, (0, *lo), (self.h_max, *hi)))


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
    min_fill: float = field(metadata={"range": (0.0, 1.0)})
    bulge_max_range_m: float = field(metadata={"range": (0.0, 20.0)})
    bulge_at: float = field(metadata={"range": (0.2, 0.9)})
    bulge_min: float = field(metadata={"range": (0.0, 1.0)})
    floor: FloorSettings
    white_balance: tuple[float, ...] = field(default=(1.0, 1.0, 1.0),
                                             metadata={"range": (0.1, 10.0)})


class BadFrame(ValueError):
    """A frame that cannot be read (wrong shape or type): it is dropped, not detected."""


def check_frame(frame: Frame) -> None:
    """Raises BadFrame unless the colour and depth images have the expected shapes.

    Raise BadFrame unless colour is H×W×3 uint8 and depth a non-empty 2-D uint16 image
    of the size its intrinsics say.
    """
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
    fill: float = 1.0  # the blob's area over its enclosing circle's


class Detector:
    """Frame → Observation, with the camera mounting from the settings."""

    def __init__(self, settings: DetectorSettings, camera: CameraSettings) -> None:
        self.settings = settings
        self.mount: Mounting = camera.mounting
        self.floor = FloorTracker(settings.floor, self.mount)
        self.radius = settings.ball_diameter_m / 2
        k = settings.morph_kernel_px
        self.kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k)) if k > 1 else None

    def downscaled(self, color: np.ndarray) -> np.ndarray:
        """The colour image at the 1/downscale resolution masks are made at."""
        f = self.settings.downscale
        return color if f == 1 else cv2.resize(
            color, (color.shape[1] // f, color.shape[0] // f), interpolation=cv2.INTER_NEAREST)

    def opened(self, mask: np.ndarray) -> np.ndarray:
        """The mask without speckle (the opening), as blobs are found in it."""
        return mask if self.kernel is None else cv2.morphologyEx(mask, cv2.MORPH_OPEN,
                                                                 self.kernel)

    def mask_blobs(self, mask: np.ndarray) -> list[tuple[Blob, np.ndarray, float]]:
        """The blobs of a downscaled, opened mask, in full-resolution pixels.

        The blobs of a downscaled, opened mask: each in full-resolution pixels, with its
        contour and its enclosing radius in mask pixels.
        """
        f = self.settings.downscale
        contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        found = []
        for c in contours:
            _, r = cv2.minEnclosingCircle(c)
            radius = (r + 0.5) * f  # the circle passes through pixel centres
            m = cv2.moments(c)
            if radius >= self.settings.min_radius_px and m["m00"] > 0:
                # the area centroid is sub-pixel even on a coarse mask
                u, v = m["m10"] / m["m00"], m["m01"] / m["m00"]
                bottom = (float(c[:, 0, 1].max()) + 1) * f - 0.5
                fill = (m["m00"] + 0.5 * cv2.arcLength(c, True)) / (math.pi * (r + 0.5) ** 2)
                found.append((Blob((u + 0.5) * f - 0.5, (v + 0.5) * f - 0.5, radius, bottom,
                                   min(1.0, fill)), c, r))
        return found

    def balanced(self, small: np.ndarray) -> np.ndarray:
        """The (downscaled) colour image with the room's white balance applied.

        The colour thresholds are for balls under a neutral light.
        """
        gains = self.settings.white_balance
        if all(g == 1.0 for g in gains):
            return small
        return cv2.multiply(small, np.array([*gains, 0.0]), dtype=cv2.CV_8U)

    def masks(self, color: np.ndarray) -> dict[str, np.ndarray]:
        """The opened mask of each ball colour, at 1/downscale resolution."""
        hsv = cv2.cvtColor(self.balanced(self.downscaled(color)), cv2.COLOR_BGR2HSV)
        return {name: self.opened(getattr(self.settings, name).mask(hsv)) for name in COLORS}

    def blobs(self, color: np.ndarray) -> dict[str, list[Blob]]:
        """Colour blobs per ball colour, found at 1/downscale resolution."""
        return {name: [b for b, _, _ in self.mask_blobs(mask)]
                for name, mask in self.masks(color).items()}

    def disc_fill(self, mask: np.ndarray, u: float, v: float, radius: float) -> float:
        """The share of the disc at full-resolution (u, v, radius) that ``mask`` covers."""
        f = self.settings.downscale
        cu, cv_, r = (u + 0.5) / f - 0.5, (v + 0.5) / f - 0.5, radius / f
        lo_u, hi_u = max(0, int(cu - r)), min(mask.shape[1], int(cu + r) + 1)
        lo_v, hi_v = max(0, int(cv_ - r)), min(mask.shape[0], int(cv_ + r) + 1)
        if lo_u >= hi_u or lo_v >= hi_v:
            return 0.0
        jj, ii = np.meshgrid(np.arange(lo_u, hi_u), np.arange(lo_v, hi_v))
        inside = (jj - cu) ** 2 + (ii - cv_) ** 2 <= r * r
        return float((mask[lo_v:hi_v, lo_u:hi_u][inside] > 0).mean()) if inside.any() else 0.0

    def _window_depth(self, frame: Frame, u: float, v: float, radius: float,
                      intr: Intrinsics) -> float | None:
        """Depth (m) of the ball's nearest point, from the valid pixels of a square inside it.

        Depth in metres of the ball's nearest point, from the valid pixels of a square
        inside its image (radius in this image's pixels).

        The median of the window sees the sphere's surface a little behind its nearest point;
        that offset follows from where the valid pixels lie, and is taken off.
        """
        hw = max(1, int(self.settings.depth_window * radius / math.sqrt(2)))
        median = self._window_median(frame, u, v, hw, intr)
        if median is None:
            return None
        q = min(1.0, _median_offset2(hw) / (radius * radius))
        return median - self.radius * (1 - math.sqrt(1 - q))

    def _window_median(self, frame: Frame, u: float, v: float, hw: int,
                       intr: Intrinsics) -> float | None:
        """Median depth in metres of the valid pixels of the (2hw+1)² window at (u, v)."""
        ui, vi = int(round(u)), int(round(v))
        if not (0 <= ui < intr.width and 0 <= vi < intr.height):
            return None
        win = frame.depth[max(0, vi - hw):vi + hw + 1, max(0, ui - hw):ui + hw + 1]
        valid = win[win > 0]
        n = valid.size
        if n < self.settings.min_depth_pixels:
            return None
        k = n // 2  # the median, as np.median gives it, at a fraction of its cost
        if n % 2:
            return float(np.partition(valid, k)[k]) * frame.depth_scale_m
        part = np.partition(valid, (k - 1, k))
        return (float(part[k - 1]) + float(part[k])) / 2 * frame.depth_scale_m

    def surface_depth(self, frame: Frame, u: float, v: float, radius: float) -> float | None:
        """Optical depth (colour camera) of the ball surface seen at colour pixel (u, v)."""
        c = frame.intrinsics
        if frame.depth_intrinsics is None:
            return self._window_depth(frame, u, v, radius, c)
        d = frame.depth_intrinsics
        m = frame.depth_from_color
        assert m is not None
        ray = np.array([(u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0])
        depth = c.fx * self.radius / max(radius, 1e-6)  # first guess: the range its size implies
        for _ in range(2):
            p = m[:3, :3] @ (ray * depth) + m[:3, 3]
            ud, vd = d.fx * p[0] / p[2] + d.cx, d.fy * p[1] / p[2] + d.cy
            zd = self._window_depth(frame, ud, vd, radius * d.fx / c.fx, d)
            if zd is None:
                return None
            depth = (zd - m[2, 3]) / float((m[:3, :3] @ ray)[2])  # along the colour ray
        return depth

    def locate(self, frame: Frame, u: float, v: float, radius: float
               ) -> tuple[np.ndarray, float, float] | None:
        """(centre in the camera frame, surface depth, size ratio) of a ball at (u, v)."""
        depth = self.surface_depth(frame, u, v, radius)
        if depth is None:
            return None
        c = frame.intrinsics
        ray = np.array([(u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0])
        unit = ray / np.linalg.norm(ray)
        centre = ray * depth + unit * self.radius
        dist = float(np.linalg.norm(centre))
        cos_t = float(unit[2])
        alpha = math.asin(min(1.0, self.radius / dist))
        expected = c.fx * math.tan(alpha) / (cos_t * cos_t)  # radial half-axis of the image
        return centre, depth, radius / expected

    def depths_along(self, frame: Frame, rays: np.ndarray, z_guess: np.ndarray,
                     hw: int) -> list[float | None]:
        """Optical depth along each colour ray, read in a small window of the depth image.

        Optical depth along each colour ray (rows of ``rays``, z = 1), read in a small
        window of the depth image (carried there at ``z_guess`` when depth has its own
        imager).
        """
        c = frame.intrinsics
        if frame.depth_intrinsics is None:
            return [self._window_median(frame, c.fx * r[0] + c.cx, c.fy * r[1] + c.cy, hw, c)
                    for r in rays]
        d, m = frame.depth_intrinsics, frame.depth_from_color
        assert m is not None
        p = (rays * z_guess[:, None]) @ m[:3, :3].T + m[:3, 3]
        along = rays @ m[2, :3]  # depth-camera z per unit of colour optical depth
        hd = max(1, round(hw * d.fx / c.fx))
        out: list[float | None] = []
        for (x, y, z), k in zip(p, along, strict=True):
            zd = self._window_median(frame, d.fx * x / z + d.cx, d.fy * y / z + d.cy, hd, d)
            out.append(None if zd is None else (zd - m[2, 3]) / float(k))
        return out

    def bulge(self, frame: Frame, u: float, v: float, radius: float,
              centre: np.ndarray) -> float | None:
        """How much of a sphere's bulge the depth shows: about 1 for a ball, 0 for flat things.

        How much of a sphere's bulge the depth shows: the depth ``bulge_at`` of the radius
        to each side of the blob's centre, less the depth at it, over the same for the
        sphere at ``centre`` (optical frame). About 1 for a ball, about 0 for a flat thing
        (paper or tape on the floor, a patch on a wall); None where depth is missing.
        """
        c, k = frame.intrinsics, self.settings.bulge_at * radius
        hw = max(1, int(0.2 * radius))
        pixels = ((u, v), (u - k, v), (u + k, v), (u, v - k), (u, v + k))
        rays = np.array([((pu - c.cx) / c.fx, (pv - c.cy) / c.fy, 1.0) for pu, pv in pixels])
        aa = np.einsum("ij,ij->i", rays, rays)
        bb = rays @ centre
        disc = bb * bb - aa * (float(centre @ centre) - self.radius ** 2)
        if (disc <= 0).any():
            return None
        sphere = (bb - np.sqrt(disc)) / aa
        # a plane's inverse depth is affine in the pixel: its centre's equals the sides' mean
        expected = float(1 / sphere[0] - (1 / sphere[1:]).mean())
        seen = self.depths_along(frame, rays, sphere, hw)
        depths = [z for z in seen if z is not None and z > 0]
        if len(depths) < len(seen) or expected <= 0:
            return None
        inverse = [1 / z for z in depths]
        return (inverse[0] - sum(inverse[1:]) / 4) / expected

    def round_enough(self, frame: Frame, blob: Blob, centre: np.ndarray) -> bool:
        """True when a blob is round like a ball, not flat like paper or tape.

        A ball's blob fills the ellipse a sphere projects to, and near enough for depth to
        resolve it, its depth bulges like a sphere's; a flat thing's does neither.
        """
        dist = float(np.linalg.norm(centre))
        if blob.fill < self.settings.min_fill * float(centre[2]) / dist:  # the ellipse's share
            return False
        if dist > self.settings.bulge_max_range_m:
            return True
        seen = self.bulge(frame, blob.u, blob.v, blob.radius, centre)
        return seen is None or seen >= self.settings.bulge_min

    def on_floor(self, height_m: float) -> bool:
        """True when a ball's centre lies one radius above the floor.

        A ball lies on the floor: its centre is one radius above it. Posters, clothes and
        whatever is seen over the walls are not.
        """
        return abs(height_m - self.radius) <= self.settings.floor_tolerance_m

    def detect(self, frame: Frame) -> Observation:
        """Raises BadFrame for a frame that cannot be read (see :func:`check_frame`)."""
        check_frame(frame)
        settings = self.settings
        floor = self.floor.update(frame_points(frame, settings.floor)) if self.floor.due() else \
            self.floor.estimate
        mount = floor.mounting(self.mount)
        found: dict[str, list[Ball]] = {}
        hidden: int | None = None
        for name, mask in self.masks(frame.color).items():
            balls: list[tuple[Ball, bool]] = []
            for blob, _, _ in self.mask_blobs(mask):
                located = self.locate(frame, blob.u, blob.v, blob.radius)
                if located is None:
                    continue
                centre, depth, ratio = located
                two = name == "blue" and settings.hidden_ratio < ratio <= settings.max_size_ratio
                if two:  # the near ball is the blob's lower end, a whole ball
                    near = Blob(blob.u, blob.bottom - blob.radius / ratio, blob.radius / ratio,
                                blob.bottom)
                    located = self.locate(frame, near.u, near.v, near.radius)
                    if located is None:
                        continue
                    centre, depth, _ = located
                    near = dataclasses.replace(near, fill=self.disc_fill(mask, near.u, near.v,
                                                                         near.radius))
                    if not self.round_enough(frame, near, centre):
                        continue
                elif not settings.min_size_ratio <= ratio <= settings.max_size_ratio or \
                        not self.round_enough(frame, blob, centre):
                    continue
                if not settings.min_range_m <= depth <= settings.max_range_m:
                    continue
                if name == "blue" and depth < settings.blue_min_range_m:
                    continue
                x, y, height = camera_to_robot(centre[None, :], mount)[0]
                if not self.on_floor(float(height)):
                    continue
                balls.append((Ball(float(x), float(y), float(np.linalg.norm(centre)),
                                   blob.radius), two))
            balls.sort(key=lambda t: t[0].range)
            found[name] = [ball for ball, _ in balls]
            if name == "blue":
                hidden = next((i for i, (_, two) in enumerate(balls) if two), None)
        return Observation(stamp=frame.stamp, blue=tuple(found["blue"]), red=tuple(found["red"]),
                           green=tuple(found["green"]), blue_hidden_behind=hidden,
                           frame=frame.number, floor=floor)
