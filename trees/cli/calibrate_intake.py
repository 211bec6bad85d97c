"""``corral calibrate-intake``: the roller measured by the camera (tools/calibrate_intake.py)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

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
    from corral.trees.tools.calibrate_intake import CalibrateIntakeRun


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``corral calibrate-intake``'s options."""
    p = sub.add_parser("calibrate-intake", help="measure how reliably the roller takes a ball "
                                                "in, by pace, with the camera counting",
                       description="Pushes one blue ball, placed about calibrate_intake.start_m "
                                   "straight ahead, calibrate_intake.pushes_per_band times at "
                                   "the pace of each band of behaviours.intake.bands_mps. "
                                   "After each push it backs to where it began and looks: a "
                                   "ball seen ahead or beside was refused; else it lets the "
                                   "ball out where the push began and sees it come out (in). "
                                   "Prints each band's count and the reliability learned "
                                   "against the configured prior; --out writes the --config "
                                   "overlay (behaviours.intake.prior_taken, prior_weight). "
                                   "Run calibrate-drive first: the paces are as calibrated. "
                                   "Any key or the safety guard stops the robot; put the "
                                   "ball back ahead when it rolls out of view.")
    add_myrio(p)
    p.add_argument("--camera", metavar="FILE",
                   help="a .bag/.db3 recording instead of the live camera (to try the "
                        "pipeline: a recording does not follow the commands)")
    p.add_argument("--out", metavar="FILE", help="write the measured behaviours.intake here")
    p.add_argument("--sim", action="store_true",
                   help="the same pushes on the embedded world's robot, its roller as the "
                        "world draws it; a simulated user puts the ball back")
    p.add_argument("--seed", type=int, default=1,
                   help="with --sim: the arena, and so the simulated roller's draws "
                        "(default 1)")
    p.add_argument("--world", metavar="WORLD",
                   help="with --sim: " + WORLD_HELP + " (default sim.world)")
    p.add_argument("--perception", choices=("render", "model"),
                   help="with --sim: rendered frames through the detector, or the model "
                        "(default sim.perception)")
    add_config(p)
    p.set_defaults(func=handle)


def handle(args: argparse.Namespace) -> int:
    """Makes the pushes (on the robot, or --sim) and prints the count against the config."""
    from corral.trees.tools import calibrate_intake

    settings = with_overrides(settings_from(args), args)
    out = Path(args.out) if args.out else None
    if out is not None and not out.parent.is_dir():  # before anything moves
        raise SettingsError(f"--out {out}: no such folder: {out.parent}")
    pushes = len(calibrate_intake.planned_pushes(settings))
    if args.sim:
        print(f"calibrate-intake: simulated robot of arena {args.seed}, {settings.sim.world} "
              f"world, {pushes} pushes", flush=True)
        test = calibrate_intake.run_in_sim(settings, args.seed)
    else:
        test = _calibrate_intake_on_robot(settings, args, pushes)
    print("\n".join(calibrate_intake.report(test)))
    if out is not None:
        calibrate_intake.write_overlay(out, test)
        print(f"wrote {out} (use it with --config)")
    return 0


def _calibrate_intake_on_robot(settings: Settings, args: argparse.Namespace, pushes: int
                               ) -> CalibrateIntakeRun:
    import time

    from corral.perception.feed import FrameFeed
    from corral.perception.realsense import RealSenseCamera, Replay
    from corral.transport.client import MyRioClient
    from corral.trees.run.robot import RobotLoop
    from corral.trees.tools import calibrate_drive, calibrate_intake

    link = link_from(settings, args)
    source: RealSenseCamera | Replay
    if args.camera:
        source = Replay(args.camera)
        print("calibrate-intake: a recording does not follow the commands: use it to try the "
              "pipeline, not for figures", flush=True)
    else:
        source = RealSenseCamera(settings.camera, wait_ms=int(settings.run.camera_wait_s * 1000),
                                 lost_s=settings.run.camera_lost_s)
    start = settings.calibrate_intake.start_m
    print(f"calibrate-intake: camera {source.describe()}; myRIO {link.host}:{link.port}. Put "
          f"one blue ball {start:.2f} m straight ahead, with 1.5 m clear ahead and aside; "
          f"{pushes} pushes follow. Put the ball back there when it rolls out of view. Any "
          "key stops the robot.", flush=True)
    client = MyRioClient(link).start()
    feed = FrameFeed(source.frames(), time.monotonic).start()
    try:
        with calibrate_drive.any_key_stops(sys.stdin) as pressed:
            return calibrate_intake.run_on_robot(
                settings, lambda **kw: RobotLoop(settings, feed, client, filters=(), **kw),
                pressed)
    finally:
        feed.close()
        client.close()  # STOP last
        source.close()
