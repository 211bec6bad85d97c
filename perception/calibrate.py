"""Colour thresholds fitted to the balls in a recording (``corral calibrate``).

The balls are found without any colour threshold: saturated blobs once the room's colour
cast is taken out (grey world: the floor and the walls are grey again; the saturation cut
is Otsu's, so it follows the room's light) that are round,
whose size matches their depth, and whose centre lies one radius above the floor plane.
Each is named by its hue, the nearest of blue, red and green; each colour's HSV range is
the spread of its balls' pixels with a margin. A colour not seen keeps its thresholds.

First the camera's mounting is fitted from the floor seen in depth (perception.floor, over
every frame), so that "on the floor" means the real floor. Then the fit checks itself: no
hue range may overlap another colour's, and on the recording itself the balls detected
with the new thresholds must be, frame by frame, the balls the calibration found. Where
they are not, the range is fitted again with tighter margins, and a colour that no margin
makes right is refused in one line.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable
from dataclasses import dataclass

import cv2
import numpy as np

from corral.perception.detector import Detector, DetectorSettings, HsvRange
from corral.perception.floor import FloorSettings, configured, fit_plane, frame_points
from corral.perception.frame import CameraSettings, Frame
from corral.perception.geometry import camera_to_robot, mounting_from_floor
from corral.perception.observation import COLORS

CANONICAL_HUE = {"blue": 110.0, "red": 0.0, "green": 60.0}  # OpenCV hue units (0-180)


@dataclass(frozen=True)
class Fit:
    """Margins of the colour fit: wider keeps balls under changing light, narrower keeps out.

    Margins of the fit: wider keeps balls under changing light, narrower keeps out
    things of a similar colour.
    """

    hue_margin: int = 5  # OpenCV hue units
    sat_margin: int = 25
    val_margin: int = 25
    min_sat: int = 40  # below this nothing is a colour, whatever Otsu says
    min_val: int = 25  # darker pixels have no stable hue
    quantile: float = 1.0  # per cent of pixels left out at each end of a range
    max_hue_width: int = 40  # a ball's hue spans less than this (wider: other things in it)
    min_floor_frames: int = 3  # frames with the floor fitted, to fit the mounting


TIGHTER = ((5, 1.0), (3, 2.5), (1, 5.0), (0, 10.0))  # (hue margin, quantile) tried in turn


def with_ranges(settings: DetectorSettings, ranges: dict[str, HsvRange]) -> DetectorSettings:
    """``settings`` with the colour ranges in ``ranges`` put in place of its own."""
    return dataclasses.replace(settings, blue=ranges.get("blue", settings.blue),
                               red=ranges.get("red", settings.red),
                               green=ranges.get("green", settings.green))


class CalibrationError(ValueError):
    """A recording the calibration cannot use; the message is one line."""


@dataclass
class Found:
    """A ball found without colour thresholds: its colour and its pixels' HSV values."""

    color: str
    hsv: np.ndarray  # (N, 3) uint8
    xy: tuple[float, float] = (0.0, 0.0)  # where, robot frame, m
    single: bool = True  # one ball alone in its blob (not two in line)


SAME_BALL_M = 0.1  # a detection this near a found ball is that ball


def disagreements(found: list[Found], seen: dict[str, list[tuple[float, float]]],
                  color: str) -> tuple[int, int]:
    """Balls of ``color`` missed, and ``color`` detections on other colours' balls, in one frame.

    (balls of ``color`` found but not detected as ``color``, detections of ``color``
    where a ball of another colour was found) in one frame.
    """
    missed = sum(1 for f in found if f.color == color and f.single
                 and not any(math.dist(f.xy, q) <= SAME_BALL_M for q in seen[color]))
    confused = sum(1 for q in seen[color] if any(
        f.color != color and math.dist(f.xy, q) <= SAME_BALL_M for f in found))
    return missed, confused


def _hue_distance(a: float, b: float) -> float:
    d = abs(a - b) % 180.0
    return min(d, 180.0 - d)


def _circular_mean_hue(h: np.ndarray) -> float:
    angle = h.astype(float) * (2 * math.pi / 180.0)
    return (math.degrees(math.atan2(np.sin(angle).mean(), np.cos(angle).mean())) / 2) % 180.0


def grey_world_gains(bgr: np.ndarray) -> np.ndarray:
    """Per-channel gains (B, G, R) that make the image's mean grey.

    Under a warm or cold light the floor and the walls become grey again, and only the balls
    stay coloured.
    """
    means = bgr.reshape(-1, 3).mean(axis=0) + 1e-6
    return means.mean() / means


def white_balance(frames: list[Frame]) -> tuple[float, float, float]:
    """The room's white balance: the median grey-world gains of the frames' lower half.

    The room's white balance: the median over frames of the grey-world gains of their
    lower half, which is mostly floor (above the walls anything may be).
    """
    gains = np.median([grey_world_gains(f.color[f.color.shape[0] // 2::4, ::4])
                       for f in frames], axis=0)
    return (round(float(gains[0]), 3), round(float(gains[1]), 3), round(float(gains[2]), 3))


@dataclass(frozen=True)
class MountFit:
    """The camera's mounting as the floor in a recording shows it (median over frames)."""

    pitch_deg: float
    roll_deg: float
    height_m: float
    frames: int  # frames whose floor was fitted
    of: int  # frames looked at


def fit_mounting(frames: list[Frame], camera: CameraSettings, settings: FloorSettings
                 ) -> MountFit:
    """The pitch, roll and height of the camera from the floor fitted in each frame."""
    prior = configured(camera.mounting)
    rng = np.random.default_rng(0)
    fits = []
    for frame in frames:
        fit = fit_plane(frame_points(frame, settings), prior, settings, rng)
        if fit is not None:
            pitch, roll = mounting_from_floor(fit[0])
            fits.append((math.degrees(pitch), math.degrees(roll), fit[1]))
    if not fits:
        return MountFit(camera.pitch_deg, camera.roll_deg, camera.mount_height_m, 0,
                        len(frames))
    pitch, roll, height = (float(np.median([f[i] for f in fits])) for i in range(3))
    return MountFit(pitch, roll, height, len(fits), len(frames))


def find_balls(frame: Frame, detector: Detector, fit: Fit) -> list[Found]:
    """The balls of one frame by shape, size, depth and the floor alone, with no colour.

    The balls of one frame, by shape, size, depth and the floor plane alone, with the
    detector's own gates (so that what it should detect is exactly these).
    """
    settings = detector.settings
    # the room's cast taken out by the white balance the detector will apply
    hsv = cv2.cvtColor(detector.balanced(detector.downscaled(frame.color)), cv2.COLOR_BGR2HSV)
    sat = hsv[:, :, 1]
    otsu, _ = cv2.threshold(sat, 0, 255, cv2.THRESH_BINARY + cv2.THRESH_OTSU)
    cut = max(fit.min_sat, int(otsu))
    mask = detector.opened(((sat >= cut) & (hsv[:, :, 2] >= fit.min_val)).astype(np.uint8)
                           * 255)
    found = []
    for b, c, _ in detector.mask_blobs(mask):
        located = detector.locate(frame, b.u, b.v, b.radius)
        if located is None:
            continue
        centre, z, ratio = located
        if not (settings.min_size_ratio <= ratio <= settings.max_size_ratio and
                settings.min_range_m <= z <= settings.max_range_m):
            continue
        robot = camera_to_robot(centre[None, :], detector.mount)[0]
        if not detector.on_floor(float(robot[2])):
            continue
        blob = np.zeros(mask.shape, np.uint8)
        cv2.drawContours(blob, [c], -1, 255, -1)
        inside = (blob > 0) & (mask > 0)
        pixels = hsv[inside]  # the thresholds are fitted to the pixels the detector sees
        hue = _circular_mean_hue(pixels[:, 0])
        name = min(CANONICAL_HUE, key=lambda k: _hue_distance(hue, CANONICAL_HUE[k]))
        two = name == "blue" and ratio > settings.hidden_ratio  # two balls in line: one detection
        if not two and not detector.round_enough(frame, b, centre):
            continue
        if name == "blue" and z < settings.blue_min_range_m:
            continue
        found.append(Found(name, pixels, (float(robot[0]), float(robot[1])), not two))
    return found


def hue_span(r: HsvRange) -> tuple[int, int]:
    """(start, width) of a hue range on the circle of 180."""
    return r.h_min, (r.h_max - r.h_min) % 180 + 1


def hues_overlap(a: HsvRange, b: HsvRange) -> bool:
    """Whether two hue ranges share a hue (either may wrap through 180)."""
    (sa, wa), (sb, wb) = hue_span(a), hue_span(b)
    return (sb - sa) % 180 < wa or (sa - sb) % 180 < wb


def clear_of(r: HsvRange, others: list[HsvRange], centre: float) -> HsvRange | None:
    """``r`` narrowed toward ``centre`` until it shares no hue with ``others``, or None.

    ``r`` narrowed, from its ends toward ``centre``, until it shares no hue with
    ``others``; None when nothing around the centre is left.
    """
    lo, width = hue_span(r)
    c = int(round((centre - lo) % 180))
    if c >= width:
        return None
    taken = [h for h in range(width)
             if any(hues_overlap(HsvRange((lo + h) % 180, (lo + h) % 180, 0, 255, 0, 255), o)
                    for o in others)]
    if c in taken:
        return None
    below = max((h for h in taken if h < c), default=-1)
    above = min((h for h in taken if h > c), default=width)
    return dataclasses.replace(r, h_min=(lo + below + 1) % 180, h_max=(lo + above - 1) % 180)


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
    mount: MountFit | None = None  # the floor fit over the frames
    camera: CameraSettings | None = None  # with the fitted mounting; None: floor not seen enough
    margins: dict[str, int] = dataclasses.field(default_factory=dict)  # hue margin used


def _fitted_camera(camera: CameraSettings, mount: MountFit) -> CameraSettings:
    return dataclasses.replace(camera, pitch_deg=round(mount.pitch_deg, 2),
                               roll_deg=round(mount.roll_deg, 2),
                               mount_height_m=round(mount.height_m, 4))


def _ranges(pixels: dict[str, list[np.ndarray]], settings: DetectorSettings, fit: Fit
            ) -> dict[str, HsvRange | str]:
    """Each seen colour's range at these margins, clear of the other colours' (or why none is)."""
    out: dict[str, HsvRange | str] = {}
    raw = {c: fit_range(np.concatenate(p), fit) for c, p in pixels.items() if p}
    for c, r in raw.items():
        others = [raw.get(o, getattr(settings, o)) for o in COLORS if o != c]
        if hue_span(r)[1] > fit.max_hue_width:
            out[c] = f"its balls' hues spread over {hue_span(r)[1]} of 180"
            continue
        clear = clear_of(r, others, _circular_mean_hue(np.concatenate(pixels[c])[:, 0]))
        out[c] = clear if clear is not None else "its hues are another colour's"
    return out


def calibrate(frames: Iterable[Frame], settings: DetectorSettings, camera: CameraSettings,
              fit: Fit = Fit()) -> tuple[Calibration, list[Frame]]:
    """Fits the camera's mounting and the colour ranges to ``frames``, and checks them.

    Fit the camera's mounting and ``s``'s colour ranges to ``frames``, and check the
    ranges on them; also returns the frames, kept for the comparison and the picture.
    """
    kept = list(frames)
    if not kept:
        raise CalibrationError("no frame in the recording")
    mount = fit_mounting(kept, camera, settings.floor)
    if mount.frames >= fit.min_floor_frames:
        camera = _fitted_camera(camera, mount)
    old, settings = settings, dataclasses.replace(settings, white_balance=white_balance(kept))
    detector = Detector(settings, camera)
    pixels: dict[str, list[np.ndarray]] = {c: [] for c in COLORS}
    found_each: list[list[Found]] = []
    for frame in kept:
        found = find_balls(frame, detector, fit)
        found_each.append(found)
        for ball in found:
            pixels[ball.color].append(ball.hsv)
    counted = {c: len(p) for c, p in pixels.items()}
    if not any(counted.values()):
        raise CalibrationError(f"no ball found in {len(kept)} frames (round, saturated, of "
                               "a size that matches its depth, on the floor)")
    chosen: dict[str, HsvRange] = {}
    why: dict[str, str] = {}
    margins: dict[str, int] = {}
    for margin, quantile in TIGHTER:  # the loosest margins that detect just what was found
        todo = [c for c in COLORS if pixels[c] and c not in chosen]
        if not todo:
            break
        trial = dataclasses.replace(fit, hue_margin=margin, quantile=quantile)
        ranges = _ranges({c: pixels[c] for c in todo}, with_ranges(settings, chosen),
                         trial)
        usable = {c: r for c, r in ranges.items() if isinstance(r, HsvRange)}
        why.update({c: r for c, r in ranges.items() if isinstance(r, str)})
        if not usable:
            continue
        seen = detections(kept, with_ranges(settings, {**chosen, **usable}), camera)
        for c, r in usable.items():
            missed, confused = (sum(n) for n in zip(*(disagreements(f, d, c) for f, d in zip(
                found_each, seen, strict=True)), strict=True))
            if not missed and not confused:
                chosen[c], margins[c] = r, margin
                why.pop(c, None)
                continue
            why[c] = (f"with hue {r.h_min}-{r.h_max} {missed} of its balls are not detected "
                      f"and {confused} detections are balls of another colour")
    refused = [c for c in COLORS if pixels[c] and c not in chosen]
    if refused:
        c = refused[0]
        raise CalibrationError(f"{c}: no range fits: {why.get(c, 'no margin fits')}; "
                               "nothing was written")
    new = with_ranges(settings, chosen)
    fitted = tuple(c for c in COLORS if pixels[c])
    fitted_camera = camera if mount.frames >= fit.min_floor_frames else None
    return Calibration(old, new, counted, len(kept), fitted, mount, fitted_camera,
                       margins), kept


def detections(frames: list[Frame], settings: DetectorSettings, camera: CameraSettings
               ) -> list[dict[str, list[tuple[float, float]]]]:
    """Where balls are detected in each frame, per colour, with settings ``s``."""
    detector = Detector(settings, camera)
    return [{c: [b.xy for b in getattr(obs, c)] for c in COLORS}
            for obs in (detector.detect(frame) for frame in frames)]


def counts(frames: list[Frame], settings: DetectorSettings, camera: CameraSettings
           ) -> list[dict[str, int]]:
    """Balls detected in each frame, per colour, with settings ``s``."""
    return [{c: len(seen[c]) for c in COLORS} for seen in detections(frames, settings, camera)]


def per_frame(found: list[dict[str, int]]) -> dict[str, float]:
    """Mean balls per frame, per colour, of :func:`counts`."""
    return {c: sum(n[c] for n in found) / max(1, len(found)) for c in COLORS}


def overlay_yaml(cal: Calibration, source: str) -> str:
    """A ``--config`` overlay of the fitted ``detector`` colour keys."""
    lines = [f"# corral calibrate: the mounting and the colour thresholds fitted to {source}",
             f"# ({cal.frames} frames; balls found: " + ", ".join(
                 f"{c} {cal.balls[c]}" for c in COLORS) + "). Use: --config this file"]
    if cal.mount is not None and cal.camera is not None:
        m, cam = cal.mount, cal.camera
        lines += [f"camera:   # from the floor fitted in {m.frames} of {m.of} frames",
                  f"  pitch_deg: {cam.pitch_deg}",
                  f"  roll_deg: {cam.roll_deg}",
                  f"  mount_height_m: {cam.mount_height_m}"]
    lines.append("detector:")
    lines.append(f"  white_balance: [{', '.join(str(g) for g in cal.new.white_balance)}]"
                 "   # B, G, R gains of this room's light")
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
    for settings, label in ((old, "before"), (new, "after")):
        tile = np.full_like(frame.color, 30)
        for c in COLORS:
            tile[getattr(settings, c).mask(hsv) > 0] = MASK_BGR[c]
        cv2.putText(tile, label, (20, 50), cv2.FONT_HERSHEY_SIMPLEX, 1.5, (255, 255, 255), 3,
                    cv2.LINE_AA)
        tiles.append(tile)
    row = np.hstack(tiles)
    return cv2.resize(row, (row.shape[1] // 3, row.shape[0] // 3), interpolation=cv2.INTER_AREA)
