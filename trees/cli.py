"""The ``corral`` command line.

User mistakes end in one line on stderr and a non-zero exit; bugs keep their traceback.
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
from corral.trees.args import WORLD_HELP
from corral.trees.calibrate_drive import CalibrateDriveError
from corral.trees.commands_logs import add_parsers as add_log_parsers
from corral.trees.commands_robot import (
    cmd_calibrate,
    cmd_calibrate_drive,
    cmd_check,
    cmd_myrio_stub,
    cmd_perceive,
    cmd_run,
    cmd_teleop,
)
from corral.trees.commands_sim import cmd_bench, cmd_sim, cmd_tree
from corral.trees.commands_tune import add_parser as add_tune_parser
from corral.trees.distributed import LOCAL
from corral.trees.runlog import LiveViewError
from corral.trees.runner import MissionError
from corral.trees.settings import SettingsError

USER_ERRORS: tuple[type[Exception], ...] = (SettingsError, CameraError, ScenarioError,
                                            CalibrationError, LiveViewError, MissionError,
                                            CalibrateDriveError)


def _add_myrio(p: argparse.ArgumentParser) -> None:
    p.add_argument("--myrio", metavar="HOST:PORT", help="the myRIO's address (overrides "
                   "myrio.host and myrio.port)")


def _add_live_host(p: argparse.ArgumentParser) -> None:
    p.add_argument("--live-host", metavar="ADDRESS",
                   help="with --live: serve on this address of the robot's PC instead of "
                        "loopback, so a laptop on its network can watch (read-only; anyone "
                        "on that network can)")


def _add_ray(p: argparse.ArgumentParser) -> None:
    """``--ray [ADDRESS]``: the missions as Ray tasks (the optional scale extra)."""
    p.add_argument("--ray", nargs="?", const=LOCAL, metavar="ADDRESS",
                   help="run each mission as a Ray task: alone, on a Ray started here; "
                        "ADDRESS: an existing cluster (auto inside one, HEAD:6379, or "
                        "ray://HEAD:10001). Needs pip install -e '.[scale]'")


def _add_config(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", metavar="FILE",
                   help="YAML overlaid on config/default.yaml (only the keys it changes)")


def build_parser() -> argparse.ArgumentParser:
    """The command line, every subcommand with its help."""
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
    p.add_argument("--port", default="4000", help="TCP port (default 4000; 0 = any)")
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

    p = sub.add_parser("calibrate", help="fit the camera's mounting and the colour thresholds "
                                         "to a recording",
                       description="Fits the camera's pitch, roll and height from the "
                                   "floor seen in depth, then finds the balls in a RealSense "
                                   "recording without colour thresholds (round, saturated "
                                   "blobs whose size matches their depth, on the floor), "
                                   "names them by hue, and writes a --config overlay of the "
                                   "mounting, the room's white balance and the detector's "
                                   "colour ranges (checked on the recording: a colour no "
                                   "range fits is refused), a picture of the masks before "
                                   "and after, and the balls detected per frame before and "
                                   "after.")
    p.add_argument("--bag", required=True, metavar="FILE", help="a .bag or .db3 recording")
    p.add_argument("--out", default="calibration.yaml", metavar="FILE",
                   help="the overlay to write (default calibration.yaml); the masks picture "
                        "goes beside it")
    _add_config(p)
    p.set_defaults(func=cmd_calibrate)

    p = sub.add_parser("sim", help="run the whole mission in the embedded simulated world",
                       description="Runs the mission tree against the embedded world: rendered "
                                   "RGB-D frames through the real detector, commands over TCP "
                                   "to a simulated myRIO. Exits 0 when the mission succeeds.")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scenario", metavar="FILE", help="arena to run (scenario YAML)")
    where.add_argument("--seed", type=int, default=1,
                       help="random legal arena from this seed (default 1)")
    p.add_argument("--planner", choices=("optimal", "greedy"), help="override planner.mode")
    p.add_argument("--perception", choices=("render", "model"),
                   help="render: images + detector (default); model: geometric, much faster")
    p.add_argument("--world", metavar="WORLD",
                   help=WORLD_HELP + " (default sim.world: realistic); ideal is the perfect "
                        "robot")
    p.add_argument("--out", metavar="DIR",
                   help="where summary.json, ticks.jsonl, tree.json, trajectory.png and "
                        "run.mcap (open it in Foxglove) go (default runs/<scenario>)")
    p.add_argument("--json", action="store_true", help="print only the summary, as JSON")
    p.add_argument("--live", action="store_true",
                   help="serve the run.mcap channels live on 127.0.0.1:<log.live_port> for "
                        "Foxglove (Open connection, Foxglove WebSocket)")
    _add_live_host(p)
    p.add_argument("--real-time", action="store_true",
                   help="with --live: simulated seconds take wall seconds, so you can watch")
    _add_config(p)
    p.set_defaults(func=cmd_sim)

    p = sub.add_parser("bench", help="many missions: success rate and times, with pictures",
                       description="Runs many simulated missions in parallel and prints a "
                                   "table: success rate with its 95 % interval, mean/median/"
                                   "p90 time, red touches, wall hits, failure reasons, and "
                                   "the mean of time ÷ the honest bound (sim/oracle.py: a time "
                                   "no run can beat) and, with --planner both, the planner's "
                                   "gain against the bound's own best ÷ nearest-first.")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--count", type=int, default=20, help="random arenas (default 20)")
    where.add_argument("--scenarios", metavar="DIR", help="every *.yaml scenario in DIR")
    p.add_argument("--seed", type=int, default=0,
                   help="first arena seed (default 0: tuning arenas are seeds below 1000; "
                        "reported figures name an unspent evaluation block, e.g. 4000)")
    p.add_argument("--planner", choices=("optimal", "greedy", "both"), default="optimal")
    p.add_argument("--perception", choices=("render", "model"), default="model",
                   help="default model: the fast geometric perception")
    p.add_argument("--world", metavar="WORLD",
                   help=WORLD_HELP + " (default sim.world: realistic)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                   help="worker processes (default: one per core)")
    p.add_argument("--out", metavar="DIR",
                   help="write runs.json, histogram.png, worst.png and each run's files")
    p.add_argument("--json", action="store_true", help="print the statistics as JSON")
    _add_ray(p)
    _add_config(p)
    p.set_defaults(func=cmd_bench)

    add_tune_parser(sub, _add_ray, _add_config)
    add_log_parsers(sub, _add_config)

    p = sub.add_parser("tree", help="print the mission tree",
                       description="Prints the mission tree; with --status, the statuses of a "
                                   "run's tree.json snapshot.")
    p.add_argument("--ascii", action="store_true", help="ASCII instead of unicode")
    p.add_argument("--status", metavar="FILE", help="tree.json written by 'corral sim --out'")
    p.add_argument("--dot", metavar="FILE", help="write Graphviz dot text (no Graphviz needed)")
    p.add_argument("--blackboard", action="store_true",
                   help="print the blackboard contract: each key, its type, who writes and who "
                        "reads it (tests/test_contract.py checks it against the tree)")
    _add_config(p)
    p.set_defaults(func=cmd_tree)

    p = sub.add_parser("run", help="run the mission on the robot (RealSense + myRIO)",
                       description="Runs the mission on the real robot: the RealSense camera "
                                   "and the myRIO over TCP at myrio.host:myrio.port, at "
                                   "run.tick_hz whether or not frames come. With --camera "
                                   "and --myrio 127.0.0.1:PORT (corral myrio-stub, or any TCP "
                                   "peer) it bench-tests the whole robot stack with no robot.")
    p.add_argument("--camera", metavar="FILE",
                   help="play this .bag/.db3 recording in real time as the camera")
    p.add_argument("--loop", action="store_true",
                   help="with --camera: start the recording again each time it ends")
    _add_myrio(p)
    p.add_argument("--log", metavar="FILE", help="write one JSON line per tick here, and "
                   "run.mcap (for Foxglove) beside it")
    p.add_argument("--live", action="store_true",
                   help="serve the run live on 127.0.0.1:<log.live_port> for Foxglove")
    _add_live_host(p)
    _add_config(p)
    p.set_defaults(func=cmd_run)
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
    _add_myrio(p)
    _add_config(p)
    p.set_defaults(func=cmd_check)
    p = sub.add_parser("teleop", help="drive the robot by hand from this terminal",
                       description="w/s forward/back, a/d left/right, q/e turn left "
                                   "(counter-clockwise)/right, space STOP, Esc or Ctrl-C "
                                   "quits. Hold a key to move; it sends STOP when the key is "
                                   "let go: on release where the terminal reports it (kitty "
                                   "keyboard protocol), else teleop.repeat_timeout_s after "
                                   "the key's last repeat, or teleop.repeat_delay_s after a "
                                   "single press (a dead man's switch). Frames go at "
                                   "run.tick_hz the whole time, STOP first and last, and the "
                                   "status line shows the command and the raw frame values.")
    _add_myrio(p)
    p.add_argument("--speed", type=float, default=0.3,
                   help="command of each key, a fraction of full scale (default 0.3)")
    p.add_argument("--live", action="store_true",
                   help="also take Foxglove's Teleop panel (geometry_msgs/Twist, JSON) on "
                        "127.0.0.1:<log.live_port>, with the same dead man's switch")
    _add_live_host(p)
    _add_config(p)
    p.set_defaults(func=cmd_teleop)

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
    _add_myrio(p)
    p.add_argument("--camera", metavar="FILE",
                   help="a .bag/.db3 recording instead of the live camera (to try the "
                        "pipeline: a recording does not follow the commands)")
    p.add_argument("--out", metavar="FILE", help="write the measured behaviours.drive here")
    p.add_argument("--sim", action="store_true",
                   help="the same sequence on the embedded world's robot, placed "
                        "calibrate_drive.sim_start_x_m in front of the basket")
    p.add_argument("--seed", type=int, default=1,
                   help="with --sim: the arena, and so the simulated drive's drawn gains "
                        "(default 1)")
    p.add_argument("--world", metavar="WORLD",
                   help="with --sim: " + WORLD_HELP + " (default sim.world)")
    p.add_argument("--perception", choices=("render", "model"),
                   help="with --sim: rendered frames through the detector, or the model "
                        "(default sim.perception)")
    _add_config(p)
    p.set_defaults(func=cmd_calibrate_drive)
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


if __name__ == "__main__":
    sys.exit(main())
