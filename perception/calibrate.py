"""Colour thresholds fitted to the balls in a recording (``corral calibrate``).

The balls are found without any colour threshold: saturated blobs once the room's colour
cast is taken out (grey world: the floor and the walls are grey again; the saturation cut
is Otsu's, so it follows the room's light) that are round,
whose size matches their depth, and whose centre lies one radius above the floor plane.
Each is named by its hue, the nearest of blue, red and green; each colour's HSV range is
the spread of its balls' pixels with a margin. A colour not seen keeps its thresholds."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable
from dataclasses import dataclass

import cv2
import numpy as np

from perception.detector import Detector, DetectorSettings, HsvRange
from perception.frame import CameraSettings, Frame
from perception.geometry import camera_to_robot
from perception.observation import COLORS

CANONICAL_HUE = {"blue": 110.0, "red": 0.0, "green": 60.0}  # OpenCV hue units (0-180)


@dataclass(frozen=True)
class Fit:
    """Margins of the fit: wider keeps balls under changing light, narrower keeps out
    things of a similar colour."""

    hue_margin: int = 5  # OpenCV hue units
    sat_margin: int = 25
    val_margin: int = 25
    min_sat: int = 40  # below this nothing is a colour, whatever Otsu says
    min_val: int = 25  # darker pixels have no stable hue
    roundness: float = 0.6  # blob area ÷ area of its enclosing circle
    quantile: float = 1.0  # per cent of pixels left out at each end of a range


class CalibrationError(ValueError):
    """A recording the calibration cannot use; the message is one line."""


@dataclass
class Found:
    """A ball found without colour thresholds: its colour and its pixels' HSV values."""

    color: str
    hsv: np.ndarray  # (N, 3) uint8


def _hue_distance(a: float, b: float) -> float:
    d = abs(a - b) % 180.0
    return min(d, 180.0 - d)


def _circular_mean_hue(h: np.ndarray) -> float:
    angle = h.astype(float) * (2 * math.pi / 180.0)
    return (math.degrees(math.atan2(np.sin(angle).mean(), np.cos(angle).mean())) / 2) % 180.0


def _grey_world(bgr: np.ndarray) -> np.ndarray:
    """The image with each channel scaled so that its mean is grey: under a warm or cold
    light the floor and the walls become grey again, and only the balls stay coloured."""
    means = bgr.reshape(-1, 3).mean(axis=0) + 1e-6
    gain = means.mean() / means
    return np.clip(bgr.astype(np.float32) * gain, 0, 255).astype(np.uint8)


def find_balls(frame: Frame, detector: Detector, fit: Fit) -> list[Found]:
    """The balls of one frame, by shape, size, depth and the floor plane alone."""
    s = detector.s
    small = detector.downscaled(frame.color)
    hsv = cv2.cvtColor(small, cv2.COLOR_BGR2HSV)
    balanced = cv2.cvtColor(_grey_world(small), cv2.COLOR_BGR2HSV)  # the room's cast taken out
    sat = balanced[:, :, 1]
    otsu, _ = cv2.threshold(sat, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    cut = max(fit.min_sat, int(otsu))
    mask = detector.opened(((sat >= cut) & (hsv[:, :, 2] >= fit.min_val)).astype(np.uint8)
                           * 255)
    found = []
    for b, c, r in detector.mask_blobs(mask):
        if cv2.contourArea(c) < fit.roundness * math.pi * r * r:
            continue
        located = detector.locate(frame, b.u, b.v, b.radius)
        if located is None:
            continue
        centre, z, ratio = located
        if not (s.min_size_ratio <= ratio <= s.max_size_ratio and
                s.min_range_m <= z <= s.max_range_m):
            continue
        if not detector.on_floor(float(camera_to_robot(centre[None, :], detector.mount)[0, 2])):
            continue
        blob = np.zeros(mask.shape, np.uint8)
        cv2.drawContours(blob, [c], -1, 255, -1)
        inside = (blob > 0) & (mask > 0)
        pixels = hsv[inside]  # the thresholds are fitted to the pixels as the camera sees them
        hue = _circular_mean_hue(balanced[inside][:, 0])  # named by the cast-free hue
        name = min(CANONICAL_HUE, key=lambda k: _hue_distance(hue, CANONICAL_HUE[k]))
        found.append(Found(name, pixels))
    return found


def fit_range(pixels: np.ndarray, fit: Fit) -> HsvRange:
    """The HSV range of a colour's ball pixels, with margins; hue may wrap through 180."""
    h = pixels[:, 0].astype(float)
    centre = _circular_mean_hue(pixels[:, 0])
    offset = (h - centre + 90.0) % 180.0 - 90.0  # signed hue distance from the centre
    q = fit.quantile
    lo, hi = np.percentile(offset, [q, 100 - q])
    h_min = int(math.floor(centre + lo - fit.hue_margin)) % 180
    h_max = int(math.ceil(centre + hi + fit.hue_margin)) % 180
    s_lo = float(np.percentile(pixels[:, 1], q))
    v_lo, v_hi = np.percentile(pixels[:, 2], [q, 100 - q])
    return HsvRange(h_min=h_min, h_max=h_max,
                    s_min=int(max(fit.min_sat, s_lo - fit.sat_margin)), s_max=255,
                    v_min=int(max(fit.min_val, v_lo - fit.val_margin)),
                    v_max=int(min(255, v_hi + fit.val_margin)))


@dataclass
class Calibration:
    """What ``corral calibrate`` found and fitted."""

    old: DetectorSettings
    new: DetectorSettings
    balls: dict[str, int]  # balls found without thresholds, per colour, over all frames
    frames: int
    fitted: tuple[str, ...]  # colours whose range was fitted (the others kept theirs)


def calibrate(frames: Iterable[Frame], s: DetectorSettings, camera: CameraSettings,
              fit: Fit = Fit()) -> tuple[Calibration, list[Frame]]:
    """Fit ``s``'s colour ranges to the balls in ``frames``; also returns the frames, kept
    for the comparison and the picture."""
    detector = Detector(s, camera)
    kept: list[Frame] = []
    pixels: dict[str, list[np.ndarray]] = {c: [] for c in COLORS}
    for frame in frames:
        kept.append(frame)
        for ball in find_balls(frame, detector, fit):
            pixels[ball.color].append(ball.hsv)
    if not kept:
        raise CalibrationError("no frame in the recording")
    counts = {c: len(p) for c, p in pixels.items()}
    if not any(counts.values()):
        raise CalibrationError(f"no ball found in {len(kept)} frames (round, saturated, of "
                               "a size that matches its depth, on the floor)")
    ranges = {c: fit_range(np.concatenate(p), fit) if p else getattr(s, c)
              for c, p in pixels.items()}
    new = dataclasses.replace(s, **ranges)
    fitted = tuple(c for c in COLORS if pixels[c])
    return Calibration(s, new, counts, len(kept), fitted), kept


def counts(frames: list[Frame], s: DetectorSettings, camera: CameraSettings
           ) -> list[dict[str, int]]:
    """Balls detected in each frame, per colour, with settings ``s``."""
    detector = Detector(s, camera)
    return [{c: len(getattr(obs, c)) for c in COLORS}
            for obs in (detector.detect(frame) for frame in frames)]


def per_frame(found: list[dict[str, int]]) -> dict[str, float]:
    """Mean balls per frame, per colour, of :func:`counts`."""
    return {c: sum(n[c] for n in found) / max(1, len(found)) for c in COLORS}


def overlay_yaml(cal: Calibration, source: str) -> str:
    """A ``--config`` overlay of the fitted ``detector`` colour keys."""
    lines = [f"# corral calibrate: colour thresholds fitted to the balls in {source}",
             f"# ({cal.frames} frames; balls found: " + ", ".join(
                 f"{c} {cal.balls[c]}" for c in COLORS) + "). Use: --config this file",
             "detector:"]
    for c in COLORS:
        r = getattr(cal.new, c)
        note = "" if c in cal.fitted else "   # not seen: unchanged"
        lines.append(f"  {c}: {{h_min: {r.h_min}, h_max: {r.h_max}, s_min: {r.s_min}, "
                     f"s_max: {r.s_max}, v_min: {r.v_min}, v_max: {r.v_max}}}{note}")
    return "\n".join(lines) + "\n"


MASK_BGR = {"blue": (255, 120, 0), "red": (0, 0, 255), "green": (0, 200, 0)}


def masks_picture(frame: Frame, old: DetectorSettings, new: DetectorSettings) -> np.ndarray:
    """The frame, then what the old and the new thresholds take in, side by side."""
    hsv = cv2.cvtColor(frame.color, cv2.COLOR_BGR2HSV)
    tiles = [frame.color.copy()]
    for s, label in ((old, "before"), (new, "after")):
        tile = np.full_like(frame.color, 30)
        for c in COLORS:
            tile[getattr(s, c).mask(hsv) > 0] = MASK_BGR[c]
        cv2.putText(tile, label, (20, 50), cv2.FONT_HERSHEY_SIMPLEX, 1.5, (255, 255, 255), 3,
                    cv2.LINE_AA)
        tiles.append(tile)
    row = np.hstack(tiles)
    return cv2.resize(row, (row.shape[1] // 3, row.shape[0] // 3), interpolation=cv2.INTER_AREA)
