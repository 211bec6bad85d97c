"""The ``corral`` command line. User mistakes end in one line on stderr and a non-zero exit;
bugs keep their traceback."""

from __future__ import annotations

import argparse
import logging
import os
import sys
from collections.abc import Callable, Sequence

from perception.realsense import CameraError
from trees.settings import Settings, SettingsError, load_settings

USER_ERRORS: tuple[type[Exception], ...] = (SettingsError, CameraError)


def _settings(args: argparse.Namespace) -> Settings:
    return load_settings(getattr(args, "config", None))


def cmd_myrio_stub(args: argparse.Namespace) -> int:
    from transport.stub import serve

    fmap = _settings(args).myrio.frame
    serve(args.host, args.port, fmap, sys.stdout, count=args.count)
    return 0


def cmd_perceive(args: argparse.Namespace) -> int:
    import json
    from pathlib import Path

    import cv2

    from perception.annotate import annotate
    from perception.detector import Detector
    from perception.realsense import Recording

    settings = _settings(args)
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
            if out is not None:
                cv2.imwrite(str(out / f"frame_{i:05d}.png"),
                            annotate(frame, obs, settings.camera.mounting, detector.radius))
    finally:
        rec.close()
    if out is not None and not args.json:
        print(f"annotated images in {out}/")
    return 0


def _add_config(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", metavar="FILE",
                   help="YAML overlaid on config/default.yaml (only the keys it changes)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="corral",
        description="Controller of the corral ball-collecting robot: a py_trees mission tree "
                    "driving an NI myRIO from RealSense RGB-D frames.")
    parser.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("myrio-stub", help="listen like a myRIO and print every frame received",
                       description="A stand-in for the myRIO on a bench: accepts the TCP "
                                   "client and prints each decoded 96-byte frame.")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default: loopback)")
    p.add_argument("--port", type=int, default=4000, help="TCP port (default 4000; 0 = any)")
    p.add_argument("--count", type=int, default=None, help="exit after this many frames")
    _add_config(p)
    p.set_defaults(func=cmd_myrio_stub)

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
    _add_config(p)
    p.set_defaults(func=cmd_perceive)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except USER_ERRORS as exc:
        print(f"corral: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # the reader (e.g. `head`) has gone: not an error of ours
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115
        return 0
    except OSError as exc:
        if exc.filename is None and exc.errno is None:
            raise
        print(f"corral: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
