"""``corral check``: the pre-flight check, one line per check, and it never moves the robot.

Each line is ``ok``, ``warn`` or ``fail`` with what was found and, where it is not ok, the
fix. The camera (a live RealSense, or a recording with ``--camera FILE``): the device, its
streams and rates against the config, its intrinsics, the floor it sees in depth against
the configured mounting, and the balls it sees now. The link: it connects to the myRIO and
sends one STOP frame, nothing else.
"""

from __future__ import annotations

import socket
import time
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Literal

from corral.perception.calibrate import fit_mounting
from corral.perception.detector import Detector
from corral.perception.frame import Frame
from corral.perception.observation import COLORS
from corral.perception.realsense import StreamInfo
from corral.transport.codec import STOP, encode
from corral.trees.settings import Settings

Level = Literal["ok", "warn", "fail"]
MOUNT_TOLERANCE_DEG, MOUNT_TOLERANCE_M = 1.0, 0.01  # beyond these the mounting fails
FRAMES = 30  # frames looked at (a second of a live camera)
LINK_TIMEOUT_S = 3.0  # the myRIO must accept the connection within this


@dataclass(frozen=True)
class Line:
    """One check's outcome."""

    level: Level
    name: str
    text: str

    def __str__(self) -> str:
        return f"{self.level:<4} {self.name}: {self.text}"


def camera_lines(info: StreamInfo, frames: list[Frame], settings: Settings) -> list[Line]:
    """The camera's checks, from what its device says and the frames it gave."""
    cam, device, i = settings.camera, info.device, info.color
    color = (i.width, i.height, info.fps)
    out = [Line("ok", "camera", ", ".join(f"{k} {v}" for k, v in device.items()))
           if device.get("name") else Line("warn", "camera", "the device gives no name, "
                                           "serial or firmware (a recording made offline?)")]
    want = (cam.width, cam.height, cam.fps)
    out.append(Line("ok", "streams", f"colour {color[0]}×{color[1]} at {color[2]} fps")
               if tuple(color) == want else Line(
                   "warn", "streams", f"colour {color[0]}×{color[1]} at {color[2]} fps, the "
                   f"config says {want[0]}×{want[1]} at {want[2]}: set camera.width, "
                   "camera.height and camera.fps"))
    fx, fy, cx, cy = i.fx, i.fy, i.cx, i.cy
    off = max(abs(fx - cam.fx) / cam.fx, abs(fy - cam.fy) / cam.fy,
              abs(cx - cam.cx) / cam.width, abs(cy - cam.cy) / cam.height)
    text = f"fx {fx:.1f} fy {fy:.1f} cx {cx:.1f} cy {cy:.1f} px"
    out.append(Line("ok", "intrinsics", text) if off <= 0.02 else Line(
        "warn", "intrinsics", f"{text}, the config says fx {cam.fx:g} fy {cam.fy:g} cx "
        f"{cam.cx:g} cy {cam.cy:g} (the detector uses the device's; set camera.fx ... to "
        "match)"))
    if not frames:
        return [*out, Line("fail", "frames", "no frame came: check the cable and the "
                                             "recording")]
    out.append(floor_line(frames, settings))
    out.append(colour_line(frames, settings))
    return out


def floor_line(frames: list[Frame], settings: Settings) -> Line:
    """The mounting the floor shows against the configured one."""
    cam = settings.camera
    m = fit_mounting(frames, cam, settings.detector.floor)
    if m.frames == 0:
        return Line("warn", "floor", f"not seen well enough in {m.of} frames to check the "
                                     "mounting: point the camera at open floor")
    d_pitch, d_roll = m.pitch_deg - cam.pitch_deg, m.roll_deg - cam.roll_deg
    d_height = m.height_m - cam.mount_height_m
    text = (f"pitch {m.pitch_deg:.2f}° (configured {cam.pitch_deg:.2f}°), roll "
            f"{m.roll_deg:.2f}° ({cam.roll_deg:.2f}°), height {m.height_m:.3f} m "
            f"({cam.mount_height_m:.3f} m)")
    wrong = [name for name, off, tol in (("pitch", d_pitch, MOUNT_TOLERANCE_DEG),
                                         ("roll", d_roll, MOUNT_TOLERANCE_DEG),
                                         ("height", d_height, MOUNT_TOLERANCE_M))
             if abs(off) > tol]
    if not wrong:
        return Line("ok", "floor", text)
    verb = "is" if len(wrong) == 1 else "are"
    return Line("fail", "floor", f"{text}: the {' and '.join(wrong)} {verb} off by more than "
                                 f"{MOUNT_TOLERANCE_DEG:g}° or {MOUNT_TOLERANCE_M * 100:g} cm; "
                                 "fit it: corral calibrate --bag <a recording> --out "
                                 "robot.yaml, then --config robot.yaml")


def colour_line(frames: list[Frame], settings: Settings) -> Line:
    """The balls seen now, per colour (the median over the frames)."""
    detector = Detector(settings.detector, settings.camera)
    seen = [detector.detect(f) for f in frames]
    per = {c: sorted(len(getattr(o, c)) for o in seen)[len(seen) // 2] for c in COLORS}
    text = ", ".join(f"{c} {n}" for c, n in per.items()) + " balls in view"
    missing = [c for c, n in per.items() if n == 0]
    if not missing:
        return Line("ok", "colours", text)
    return Line("warn", "colours", f"{text}: no {' or '.join(missing)} ball seen; if one is in "
                                   "view, fit the colours: corral calibrate --bag <a recording>")


def link_line(host: str, port: int, settings: Settings) -> Line:
    """Connects to the myRIO and sends one STOP frame."""
    started = time.monotonic()
    try:
        with socket.create_connection((host, port), timeout=LINK_TIMEOUT_S) as conn:
            conn.sendall(encode(STOP, settings.myrio.frame))
    except OSError as exc:
        return Line("fail", "link", f"no myRIO at {host}:{port} ({exc.strerror or exc}, "
                                    f"after {time.monotonic() - started:.1f} s): is it on, "
                                    "on this network, and is myrio.host/--myrio its address?")
    return Line("ok", "link", f"{host}:{port} accepted the connection and a STOP frame")


def calibration_lines(settings: Settings, defaults: Settings) -> list[Line]:
    """Whether the drive and the roller were measured: ``warn`` where they are the defaults.

    A drive or a roller left as ``config/default.yaml`` has them is a guess: the missions
    then start unsure of them (the drive's gains within ``gain_sigma``, the roller a family's).
    """
    lines = []
    drive, intake = settings.behaviours.drive, settings.behaviours.intake
    if drive == defaults.behaviours.drive:
        lines.append(Line("warn", "drive", "behaviours.drive is the default, not measured on "
                                           "this robot: run corral calibrate-drive --out "
                                           "drive.yaml, and use it with --config"))
    else:
        lines.append(Line("ok", "drive", f"measured: forward {drive.forward_full_mps:g} m/s, "
                                         f"sideways {drive.lateral_full_mps:g} m/s, turn "
                                         f"{drive.turn_full_deg_s:g} deg/s at full scale"))
    if (intake.prior_taken, intake.prior_weight) == (defaults.behaviours.intake.prior_taken,
                                                      defaults.behaviours.intake.prior_weight):
        lines.append(Line("warn", "roller", "behaviours.intake's prior is a roller not yet "
                                            "measured: run corral calibrate-intake --out "
                                            "intake.yaml (after the drive), and use it with "
                                            "--config"))
    else:
        taken = ", ".join(f"{p:.2f}" for p in intake.prior_taken)
        edges = ", ".join(f"{e:g}" for e in intake.bands_mps)
        lines.append(Line("ok", "roller", f"measured: taken in {taken} up to {edges} m/s"))
    return lines


def first_frames(frames: Iterator[Frame], count: int = FRAMES) -> list[Frame]:
    """Up to ``count`` frames from a source."""
    out = []
    for frame in frames:
        out.append(frame)
        if len(out) >= count:
            break
    return out
