"""``corral check``: the pre-flight check, which never moves the robot (trees/tools/check.py)."""

from __future__ import annotations

import argparse

from corral.perception.realsense import CameraError
from corral.trees.cli.options import add_config, add_myrio, link_from, settings_from


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``corral check``'s options."""
    p = sub.add_parser("check", help="the pre-flight check: camera, mounting, colours, link",
                       description="One line per check (ok, warn or fail, with the fix): the "
                                   "camera's device, streams, rates and intrinsics against the "
                                   "config, the floor it sees against the configured mounting "
                                   "(fails beyond 1° or 1 cm), the balls in view per colour, "
                                   "and the link to the myRIO (it connects and sends one STOP "
                                   "frame). It never moves the robot. Exits 0 when nothing "
                                   "fails.")
    p.add_argument("--camera", metavar="FILE",
                   help="check this .bag/.db3 recording instead of the live camera")
    add_myrio(p)
    add_config(p)
    p.set_defaults(func=handle)


def handle(args: argparse.Namespace) -> int:
    """Prints one line per check; exits 1 when any check fails, else 0."""
    from corral.perception.realsense import RealSenseCamera, Recording
    from corral.trees.settings import load_settings
    from corral.trees.tools.check import (
        Line,
        calibration_lines,
        camera_lines,
        first_frames,
        link_line,
    )

    settings = settings_from(args)
    link = link_from(settings, args)
    lines: list[Line] = []
    try:
        source = Recording(args.camera) if args.camera else RealSenseCamera(settings.camera)
    except CameraError as exc:
        lines.append(Line("fail", "camera", str(exc)))
    else:
        try:
            frames = first_frames(source.frames())
            lines += camera_lines(source.stream_info(), frames, settings)
        except CameraError as exc:
            lines.append(Line("fail", "camera", str(exc)))
        finally:
            source.close()
    lines.append(link_line(link.host, link.port, settings))
    lines += calibration_lines(settings, load_settings())
    for line in lines:
        print(line, flush=True)
    return 1 if any(line.level == "fail" for line in lines) else 0
