"""``corral perceive``: the ball detector over a RealSense recording, frame by frame."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from corral.trees.cli.options import add_config, settings_from


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``corral perceive``'s options."""
    p = sub.add_parser("perceive", help="run the ball detector over a RealSense recording",
                       description="Plays a RealSense recording (ROS 1 .bag or ROS 2 .db3) "
                                   "frame by frame through the detector. Stream formats, "
                                   "intrinsics and extrinsics come from the file.")
    p.add_argument("--bag", required=True, metavar="FILE", help="the .bag or .db3 recording")
    p.add_argument("--json", action="store_true",
                   help="one JSON object per frame: frame, stamp, blue/red/green [[x, y], ...]")
    p.add_argument("--out", metavar="DIR", help="write annotated PNG images of each frame here")
    p.add_argument("--full-align", action="store_true",
                   help="align the whole depth image with rs.align first (the slow reference)")
    add_config(p)
    p.set_defaults(func=handle)


def handle(args: argparse.Namespace) -> int:
    """Prints (or writes as JSON, or annotated PNGs) what the detector finds in each frame."""
    import json

    import cv2

    from corral.perception.annotate import annotate
    from corral.perception.detector import Detector
    from corral.perception.realsense import Recording

    settings = settings_from(args)
    detector = Detector(settings.detector, settings.camera)
    out = Path(args.out) if args.out else None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    rec = Recording(args.bag, align=args.full_align)
    if not args.json:
        print(rec.describe())
        print(f"{'frame':>5} {'stamp s':>8}  blue / red / green (x, y) m in the robot frame")
    try:
        for i, frame in enumerate(rec.frames()):
            obs = detector.detect(frame)
            if args.json:
                def pts(balls: tuple) -> list:
                    return [[round(b.x, 4), round(b.y, 4)] for b in balls]
                print(json.dumps({"frame": i, "stamp": round(frame.stamp, 6),
                                  "blue": pts(obs.blue), "red": pts(obs.red),
                                  "green": pts(obs.green)}), flush=True)
            else:
                def fmt(balls: tuple) -> str:
                    return " ".join(f"({b.x:.2f},{b.y:+.2f})" for b in balls) or "-"
                hidden = "  (a blue ball hides another)" if obs.blue_hidden_behind is not None \
                    else ""
                print(f"{i:>5} {frame.stamp:>8.3f}  {fmt(obs.blue)} / {fmt(obs.red)} / "
                      f"{fmt(obs.green)}{hidden}")
            mount = settings.camera.mounting if obs.floor is None else \
                obs.floor.mounting(settings.camera.mounting)
            if out is not None:
                cv2.imwrite(str(out / f"frame_{i:05d}.png"),
                            annotate(frame, obs, mount, detector.radius))
    finally:
        rec.close()
    floor, cam = detector.floor.estimate, settings.camera
    if not args.json:
        print(f"floor ({floor.source}): pitch {math.degrees(floor.pitch_rad):.2f}° (configured "
              f"{cam.pitch_deg:.2f}°), roll {math.degrees(floor.roll_rad):.2f}° "
              f"({cam.roll_deg:.2f}°), height {floor.height_m:.3f} m "
              f"({cam.mount_height_m:.3f} m)")
    if out is not None and not args.json:
        print(f"annotated images in {out}/")
    return 0
