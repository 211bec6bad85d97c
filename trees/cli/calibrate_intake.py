"""``corral calibrate-intake``: the roller measured by the camera (tools/calibrate_intake.py)."""

from __future__ import annotations

import argparse

from corral.trees.cli.calibrate_drive import add_calibration_options, on_robot, out_path
from corral.trees.cli.options import settings_from, with_overrides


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
    add_calibration_options(p, "behaviours.intake", "the same pushes on the embedded world's "
                            "robot, its drive measured first; a simulated user puts the ball "
                            "back", "the simulated roller's and drive's draws")
    p.set_defaults(func=handle)


def handle(args: argparse.Namespace) -> int:
    """Makes the pushes (on the robot, or --sim) and prints the count against the config."""
    from corral.trees.tools import calibrate_intake

    settings = with_overrides(settings_from(args), args)
    out = out_path(args)
    pushes = len(calibrate_intake.planned_pushes(settings))
    if args.sim:
        print(f"calibrate-intake: simulated robot of arena {args.seed}, {settings.sim.world} "
              f"world, {pushes} pushes", flush=True)
        test = calibrate_intake.run_in_sim(settings, args.seed)
    else:
        start = settings.calibrate_intake.start_m
        test = on_robot(settings, args, "calibrate-intake",
                        f"put one blue ball {start:.2f} m straight ahead, with 1.5 m clear "
                        f"ahead and aside; {pushes} pushes follow. Put the ball back there "
                        "when it rolls out of view.", calibrate_intake.run_on_robot)
    print("\n".join(calibrate_intake.report(test)))
    if out is not None:
        calibrate_intake.write_overlay(out, test)
        print(f"wrote {out} (use it with --config)")
    return 0

