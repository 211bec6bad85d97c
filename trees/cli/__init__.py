"""The ``corral`` command line: one module per command, each its options and its handler.

``trees/cli/<command>.py`` holds a command's parser (``add_parser``) and what it does
(``handle``), calling into the tree, the ways to run it, the tools or the logs; the options
several commands share are in ``options.py``. User mistakes end in one line on stderr and a
non-zero exit; bugs keep their traceback.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
from collections.abc import Callable, Sequence

from corral.perception.calibrate import CalibrationError
from corral.perception.realsense import CameraError
from corral.sim.scenario import ScenarioError
from corral.trees.cli import (
    bench,
    calibrate,
    calibrate_drive,
    calibrate_intake,
    check,
    fit_world,
    myrio_stub,
    perceive,
    replay,
    run,
    sim,
    teleop,
    tree,
    tune,
)
from corral.trees.logs.runlog import LiveViewError
from corral.trees.runner import MissionError
from corral.trees.settings import SettingsError
from corral.trees.tools.calibrate_drive import CalibrateDriveError
from corral.trees.tools.calibrate_intake import CalibrateIntakeError

USER_ERRORS: tuple[type[Exception], ...] = (SettingsError, CameraError, ScenarioError,
                                            CalibrationError, LiveViewError, MissionError,
                                            CalibrateDriveError, CalibrateIntakeError)
# in the order ``corral --help`` lists them
COMMANDS = (myrio_stub, perceive, calibrate, sim, bench, tune, replay, fit_world, tree, run,
            check, teleop, calibrate_drive, calibrate_intake)


def build_parser() -> argparse.ArgumentParser:
    """The command line, every subcommand with its help."""
    parser = argparse.ArgumentParser(
        prog="corral",
        description="Controller of the corral ball-collecting robot: a py_trees mission tree "
                    "driving an NI myRIO from RealSense RGB-D frames.")
    parser.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.add_parser(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Runs the command line; a user's mistake is one line and a non-zero exit."""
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
