"""``corral calibrate-drive``: the drive measured by the camera (trees/tools/calibrate_drive.py)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

from corral.trees.cli.options import (
    WORLD_HELP,
    add_config,
    add_myrio,
    link_from,
    settings_from,
    with_overrides,
)
from corral.trees.settings import Settings, SettingsError

if TYPE_CHECKING:
    from corral.trees.run.robot import RobotLoop

T = TypeVar("T")


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``corral calibrate-drive``'s options."""
    p = sub.add_parser("calibrate-drive", help="measure the drive with the camera, from in "
                                               "front of the basket",
                       description="Drives a short scripted sequence (forward and back, left "
                                   "and right, a turn each way, each at two speeds, back to "
                                   "the start before each) with both green balls in view, "
                                   "measures each move from the green balls' pose, and fits "
                                   "behaviours.drive: the full-scale speeds, the turn rate "
                                   "and the response time. Prints them against the "
                                   "configured ones; --out writes the --config overlay. Any "
                                   "key or the safety guard stops the robot.")
    add_calibration_options(p, "behaviours.drive", "the same sequence on the embedded world's "
                            "robot, placed calibrate_drive.sim_start_x_m in front of the basket",
                            "the simulated drive's drawn gains")
    p.set_defaults(func=handle)


def handle(args: argparse.Namespace) -> int:
    """Drives the moves (on the robot, or --sim) and prints the fit against the config."""
    from corral.trees.tools import calibrate_drive

    settings = with_overrides(settings_from(args), args)
    out = out_path(args)
    configured = settings.behaviours.drive
    if args.sim:
        print(f"calibrate-drive: simulated robot of arena {args.seed}, {settings.sim.world} "
              f"world, {settings.calibrate_drive.sim_start_x_m:g} m in front of the basket",
              flush=True)
        test = calibrate_drive.run_in_sim(settings, args.seed)
    else:
        test = on_robot(settings, args, "calibrate-drive", "the robot moves about in front of "
                        "the basket.", calibrate_drive.run_on_robot)
    print("\n".join(calibrate_drive.report(test, configured)))
    if out is not None:
        calibrate_drive.write_overlay(out, test.fit)
        print(f"wrote {out} (use it with --config)")
    return 0


def add_calibration_options(p: argparse.ArgumentParser, measured: str, sim_help: str,
                            drawn: str) -> None:
    """The options calibrate-drive and calibrate-intake share: the robot, or ``--sim``."""
    add_myrio(p)
    p.add_argument("--camera", metavar="FILE",
                   help="a .bag/.db3 recording instead of the live camera (to try the "
                        "pipeline: a recording does not follow the commands)")
    p.add_argument("--out", metavar="FILE", help=f"write the measured {measured} here")
    p.add_argument("--sim", action="store_true", help=sim_help)
    p.add_argument("--seed", type=int, default=1,
                   help=f"with --sim: the arena, and so {drawn} (default 1)")
    p.add_argument("--world", metavar="WORLD",
                   help="with --sim: " + WORLD_HELP + " (default sim.world)")
    p.add_argument("--perception", choices=("render", "model"),
                   help="with --sim: rendered frames through the detector, or the model "
                        "(default sim.perception)")
    add_config(p)


def out_path(args: argparse.Namespace) -> Path | None:
    """``--out``, checked before anything moves."""
    out = Path(args.out) if args.out else None
    if out is not None and not out.parent.is_dir():
        raise SettingsError(f"--out {out}: no such folder: {out.parent}")
    return out


def on_robot(settings: Settings, args: argparse.Namespace, command: str, intro: str,
             run: Callable[[Settings, Callable[..., RobotLoop], Callable[[], bool]], T]) -> T:
    """A calibration's tree on the robot: the camera (or ``--camera``), the myRIO, any key stops.

    ``run(settings, loop_factory, pressed)`` runs it; the robot is stopped last, whatever.
    """
    import time

    from corral.perception.feed import FrameFeed
    from corral.perception.realsense import RealSenseCamera, Replay
    from corral.transport.client import MyRioClient
    from corral.trees.run.robot import RobotLoop
    from corral.trees.tools import calibrate_drive

    link = link_from(settings, args)
    source: RealSenseCamera | Replay
    if args.camera:
        source = Replay(args.camera)
        print(f"{command}: a recording does not follow the commands: use it to try the "
              "pipeline, not for figures", flush=True)
    else:
        source = RealSenseCamera(settings.camera, wait_ms=int(settings.run.camera_wait_s * 1000),
                                 lost_s=settings.run.camera_lost_s)
    print(f"{command}: camera {source.describe()}; myRIO {link.host}:{link.port}; {intro} Any "
          "key stops it.", flush=True)
    client = MyRioClient(link).start()
    feed = FrameFeed(source.frames(), time.monotonic).start()
    try:
        with calibrate_drive.any_key_stops(sys.stdin) as pressed:
            return run(settings, lambda **kw: RobotLoop(settings, feed, client, filters=(), **kw),
                       pressed)
    finally:
        feed.close()
        client.close()  # STOP last
        source.close()
