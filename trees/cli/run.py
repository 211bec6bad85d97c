"""``corral run``: the mission on the robot, RealSense and myRIO (trees/run/robot.py)."""

from __future__ import annotations

import argparse
from pathlib import Path

from corral.trees.cli.options import (
    add_config,
    add_live_host,
    add_myrio,
    link_from,
    live_host,
    settings_from,
)
from corral.trees.settings import SettingsError


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``corral run``'s options."""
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
    add_myrio(p)
    p.add_argument("--log", metavar="FILE", help="write one JSON line per tick here, and "
                   "run.mcap (for Foxglove) beside it")
    p.add_argument("--live", action="store_true",
                   help="serve the run live on 127.0.0.1:<log.live_port> for Foxglove")
    add_live_host(p)
    add_config(p)
    p.set_defaults(func=handle)


def handle(args: argparse.Namespace) -> int:
    """Runs the mission on the robot until it ends or is stopped, and stops it; 1 on failure."""
    import signal
    import time

    from corral.perception.feed import FrameFeed
    from corral.perception.realsense import RealSenseCamera, Replay
    from corral.transport.client import MyRioClient
    from corral.trees.logs.runlog import RunLog
    from corral.trees.logs.ticklog import run_record
    from corral.trees.run.robot import RobotLoop

    settings = settings_from(args)
    if args.loop and not args.camera:
        raise SettingsError("--loop: goes with --camera FILE (a recording to play again)")
    link = link_from(settings, args)
    print(f"settings: {settings.source}", flush=True)
    # the logs first: a bad path or a live-view port in use is one line before anything starts
    if args.log:  # runs/3/ticks.jsonl: the run's own folder, made if new
        Path(args.log).parent.mkdir(parents=True, exist_ok=True)
    log = open(args.log, "w") if args.log else None  # noqa: SIM115
    mcap = Path(args.log).parent / "run.mcap" if args.log and settings.log.mcap else None
    arena = settings.behaviours.arena
    host = live_host(args)
    runlog = None if mcap is None and not args.live else RunLog(
        settings.log, settings.camera, (arena.length_m, arena.width_m), mcap,
        live=args.live, ball_diameter_m=settings.detector.ball_diameter_m, never_wait=True,
        live_host=host, run=run_record(settings, "robot"))
    if runlog is not None and runlog.port is not None:
        print(f"live view: ws://{host}:{runlog.port} (Foxglove: Open connection)", flush=True)
    source: RealSenseCamera | Replay
    try:
        if args.camera:
            source = Replay(args.camera, loop=args.loop)
        else:
            source = RealSenseCamera(settings.camera,
                                     wait_ms=int(settings.run.camera_wait_s * 1000),
                                     lost_s=settings.run.camera_lost_s)
    except BaseException:
        for opened in (log, runlog):
            if opened is not None:
                opened.close()
        raise
    print(f"camera: {source.describe()}", flush=True)
    client = MyRioClient(link).start()
    up = client.wait_connected(link.connect_timeout_s * 2)
    print(f"myRIO: {link.host}:{link.port} "
          f"{'connected' if up else 'not answering (the robot stays stopped until it does)'}",
          flush=True)
    feed = FrameFeed(source.frames(), time.monotonic).start()
    loop = RobotLoop(settings, feed, client, log_file=log, runlog=runlog)
    signal.signal(signal.SIGTERM, lambda *_: loop.request_stop())  # stop the robot first
    try:
        outcome = loop.run()
    finally:
        feed.close()
        client.close()  # sends a last STOP
        source.close()
        if log is not None:
            log.close()
        if runlog is not None:
            runlog.close()
    extra = f", {source.dropped} dropped in the file" if isinstance(source, Replay) else ""
    print(f"{outcome.reason} after {outcome.ticks} ticks ({outcome.frames} frames"
          f"{extra}, {outcome.bad_frames} unreadable; STOP in {outcome.stop_ticks} ticks); "
          "the robot was stopped")
    return 1 if outcome.status == "FAILURE" else 0
