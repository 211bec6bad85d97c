"""The ``corral`` command line.

User mistakes end in one line on stderr and a non-zero exit; bugs keep their traceback.
"""

from __future__ import annotations

import argparse
import logging
import math
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from config import key_name
from perception.calibrate import CalibrationError
from perception.realsense import CameraError
from sim.scenario import ScenarioError
from transport.client import LinkSettings
from trees.runlog import LiveViewError
from trees.runner import MissionError
from trees.settings import Settings, SettingsError, load_settings

USER_ERRORS: tuple[type[Exception], ...] = (SettingsError, CameraError, ScenarioError,
                                            CalibrationError, LiveViewError, MissionError)


def _settings(args: argparse.Namespace) -> Settings:
    return load_settings(getattr(args, "config", None))


def cmd_myrio_stub(args: argparse.Namespace) -> int:
    """``corral myrio-stub``."""
    from transport.stub import serve

    fmap = _settings(args).myrio.frame
    serve(args.host, port_number("--port", args.port, any_port=True), fmap, sys.stdout,
          count=args.count)
    return 0


def cmd_perceive(args: argparse.Namespace) -> int:
    """``corral perceive``."""
    import json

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


def _with_overrides(settings: Settings, args: argparse.Namespace) -> Settings:
    import dataclasses

    replace = dataclasses.replace
    if getattr(args, "planner", None):
        settings = replace(settings, planner=replace(settings.planner, mode=args.planner))
    if getattr(args, "perception", None):
        settings = replace(settings, sim=replace(settings.sim, perception=args.perception))
    if getattr(args, "world", None):
        settings = replace(settings, sim=replace(settings.sim, world=args.world))
    return settings


def cmd_calibrate(args: argparse.Namespace) -> int:
    """``corral calibrate``."""
    import cv2

    from perception.calibrate import calibrate, counts, masks_picture, overlay_yaml, per_frame
    from perception.realsense import Recording

    settings = _settings(args)
    out = Path(args.out)
    rec = Recording(args.bag)
    try:
        cal, frames = calibrate(rec.frames(), settings.detector, settings.camera)
    finally:
        rec.close()
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(overlay_yaml(cal, args.bag))
    before_each = counts(frames, cal.old, settings.camera)
    after_each = counts(frames, cal.new, cal.camera or settings.camera)
    before, after = per_frame(before_each), per_frame(after_each)
    most = max(range(len(frames)), key=lambda i: sum(after_each[i].values()))
    found = frames[most]  # the frame the new thresholds find most in, for the picture
    picture = out.with_name(out.stem + "-masks.png")
    cv2.imwrite(str(picture), masks_picture(found, cal.old, cal.new))
    cam, m = settings.camera, cal.mount
    assert m is not None
    if cal.camera is not None:
        print(f"mounting from the floor in {m.frames} of {m.of} frames: pitch {m.pitch_deg:.2f}° "
              f"(configured {cam.pitch_deg:.2f}°), roll {m.roll_deg:.2f}° "
              f"({cam.roll_deg:.2f}°), height {m.height_m:.3f} m ({cam.mount_height_m:.3f} m)")
    else:
        print(f"mounting not fitted: the floor was seen well enough in {m.frames} of {m.of} frames "
              "(too little floor in the lower image); the configured mounting stays")
    print(f"{cal.frames} frames; balls found without thresholds: " +
          ", ".join(f"{c} {n}" for c, n in cal.balls.items()))
    print(f"{'colour':>6} {'before':>7} {'after':>7}  balls detected per frame")
    for c in before:
        kept = "" if c in cal.fitted else "  (not seen: thresholds unchanged)"
        print(f"{c:>6} {before[c]:>7.2f} {after[c]:>7.2f}{kept}")
    print(f"overlay: {out} (use: --config {out})   masks before/after: {picture}")
    return 0


def cmd_sim(args: argparse.Namespace) -> int:
    """``corral sim``."""
    import json

    from sim.scenario import generate, load_scenario
    from trees.simulate import simulate

    settings = _with_overrides(_settings(args), args)
    scenario = load_scenario(args.scenario) if args.scenario else generate(args.seed)
    out = Path(args.out) if args.out else Path("runs") / scenario.name
    if args.real_time and not args.live:
        raise SettingsError("--real-time: goes with --live (paces the run for a viewer)")
    result = simulate(settings, scenario, out, live=args.live, real_time=args.real_time)
    s = result.summary
    if args.json:
        print(json.dumps(s))
    else:
        verdict = "SUCCESS" if s["success"] else "FAILED"
        print(f"{s['scenario']}: {verdict} in {s['time_s']:.1f} s simulated ({s['ticks']} ticks, "
              f"{s['planner']} planner, {settings.sim.perception} perception, {s['world']} world)")
        print(f"  blue collected {s['blue_collected']}, delivered {s['blue_delivered']}; "
              f"red collected {s['red_collected']}, touched {s['red_touched']}; "
              f"wall hits {s['wall_hits']}")
        print(f"  {s['reason']}")
        print(f"  picture: {out / 'trajectory.png'}   log: {out / 'ticks.jsonl'}")
        if settings.log.mcap:
            print(f"  Foxglove: {out / 'run.mcap'} (layout: docs/foxglove-layout.json)")
    return 0 if s["success"] else 1


def apply_statuses(root: Any, statuses: object, path: object) -> None:
    """Sets each named behaviour's status from a tree.json snapshot.

    Set each named behaviour's status from a tree.json snapshot; a file that is not one
    is a one-line SettingsError naming it.
    """
    from py_trees.common import Status

    names = [s.name for s in Status]
    if not isinstance(statuses, dict):
        raise SettingsError(f"{path}: expected a mapping of behaviour names to statuses, got "
                            f"{type(statuses).__name__}")
    for name, status in statuses.items():
        if status not in names:
            raise SettingsError(f"{path}: {key_name(name)}: expected one of {', '.join(names)}, "
                                f"got {status!r}")
    for node in root.iterate():
        if node.name in statuses:
            node.status = Status[statuses[node.name]]


def load_statuses(root: Any, path: Path) -> None:
    """Read a tree.json snapshot into the tree's statuses; one line if it is not one."""
    import json

    try:
        statuses = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise SettingsError(f"{path}: expected a tree.json snapshot from 'corral sim --out': "
                            f"{' '.join(str(exc).split())}") from None
    apply_statuses(root, statuses, path)


def cmd_tree(args: argparse.Namespace) -> int:
    """``corral tree``."""
    import py_trees

    from trees.mission import create_mission_tree

    root = create_mission_tree(_settings(args))
    if args.status:
        load_statuses(root, Path(args.status))
    if args.dot:
        Path(args.dot).write_text(py_trees.display.dot_tree(root).to_string())
        print(f"wrote {args.dot}")
        return 0
    show = bool(args.status)
    text = py_trees.display.ascii_tree(root, show_status=show) if args.ascii else \
        py_trees.display.unicode_tree(root, show_status=show)
    print(text)
    return 0


def _is_port(text: str, low: int) -> bool:
    return text.isdigit() and low <= int(text) <= 65535


def port_number(option: str, value: int | str, any_port: bool = False) -> int:
    """A TCP port given on the command line, or a one-line SettingsError naming the option.

    A TCP port given on the command line, or a one-line SettingsError naming the option
    (``any_port``: 0 asks for any free one). Every ``--port`` and ``HOST:PORT`` is checked
    by :func:`_is_port`.
    """
    low, text = (0 if any_port else 1), str(value)
    if not _is_port(text, low):
        raise SettingsError(f"{option}: expected a port in {low}-65535, got {text!r}")
    return int(text)


def parse_address(text: str, option: str = "--myrio") -> tuple[str, int]:
    """``HOST:PORT`` → (host, port), or a one-line SettingsError naming the value."""
    host, sep, port = text.rpartition(":")
    if not sep or not host or not _is_port(port, 1):
        raise SettingsError(f"{option}: expected HOST:PORT with a port in 1-65535, got {text!r}")
    return host.strip("[]"), int(port)


def _link(settings: Settings, args: argparse.Namespace) -> LinkSettings:
    """The myRIO link from the settings, with ``--myrio HOST:PORT`` over it."""
    import dataclasses

    if not args.myrio:
        return settings.myrio
    host, port = parse_address(args.myrio)
    return dataclasses.replace(settings.myrio, host=host, port=port)


def cmd_check(args: argparse.Namespace) -> int:
    """``corral check``."""
    from perception.realsense import RealSenseCamera, Recording
    from trees.check import Line, camera_lines, first_frames, link_line

    settings = _settings(args)
    link = _link(settings, args)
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
    for line in lines:
        print(line, flush=True)
    return 1 if any(line.level == "fail" for line in lines) else 0


def cmd_teleop(args: argparse.Namespace) -> int:
    """``corral teleop``."""
    from transport.client import MyRioClient
    from trees import teleop

    settings = _settings(args)
    if not 0.0 < args.speed <= 1.0:
        raise SettingsError(f"--speed: expected a fraction of full scale in (0, 1], got "
                            f"{args.speed:g}")
    if not sys.stdin.isatty():
        raise SettingsError("corral teleop: needs a terminal to read keys from (stdin is not "
                            "one)")
    link = _link(settings, args)
    print(f"teleop: myRIO at {link.host}:{link.port}, speed {args.speed:g}, frames at "
          f"{settings.run.tick_hz:g} Hz; STOP {teleop.DEAD_MAN_S:g} s after the last key",
          flush=True)
    client = MyRioClient(link).start()
    try:
        sent = teleop.run(client, link.frame, settings.run.tick_hz, args.speed)
    finally:
        client.close()  # STOP last
    print(f"teleop: {sent} frames sent; the last was STOP", flush=True)
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    """``corral run``."""
    import signal
    import time

    from perception.feed import FrameFeed
    from perception.realsense import RealSenseCamera, Replay
    from transport.client import MyRioClient
    from trees.robot import RobotLoop
    from trees.runlog import RunLog

    settings = _settings(args)
    if args.loop and not args.camera:
        raise SettingsError("--loop: goes with --camera FILE (a recording to play again)")
    link = _link(settings, args)
    print(f"settings: {settings.source}", flush=True)
    # the logs first: a bad path or a live-view port in use is one line before anything starts
    log = open(args.log, "w") if args.log else None  # noqa: SIM115
    mcap = Path(args.log).parent / "run.mcap" if args.log and settings.log.mcap else None
    arena = settings.behaviours.arena
    runlog = None if mcap is None and not args.live else RunLog(
        settings.log, settings.camera, (arena.length_m, arena.width_m), mcap,
        live=args.live, ball_diameter_m=settings.detector.ball_diameter_m, never_wait=True)
    if runlog is not None and runlog.port is not None:
        print(f"live view: ws://127.0.0.1:{runlog.port} (Foxglove: Open connection)", flush=True)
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


def cmd_bench(args: argparse.Namespace) -> int:
    """``corral bench``."""
    import json

    from trees.bench import run_bench, scenarios_from, stats, table, write_outputs

    settings = _with_overrides(_settings(args), args)
    if args.count < 1 or args.jobs < 1:
        raise SettingsError("bench: --count and --jobs take a whole number of at least 1")
    scenarios = scenarios_from(args.count, args.seed, args.scenarios)
    planners = ["optimal", "greedy"] if args.planner == "both" else [args.planner]
    out = Path(args.out) if args.out else None
    runs_by_planner = run_bench(settings, scenarios, planners, args.jobs, out)
    if out is not None:
        write_outputs(runs_by_planner, out)
    if args.json:
        print(json.dumps({p: stats(runs) for p, runs in runs_by_planner.items()}))
    else:
        print(f"{len(scenarios)} arenas, {settings.sim.perception} perception, "
              f"{settings.sim.world} world")
        print(table(runs_by_planner), end="")
        if out is not None:
            print(f"runs: {out / 'runs.json'}  histogram: {out / 'histogram.png'}  "
                  f"worst runs: {out / 'worst.png'}")
    return 0


def _add_myrio(p: argparse.ArgumentParser) -> None:
    p.add_argument("--myrio", metavar="HOST:PORT", help="the myRIO's address (overrides "
                   "myrio.host and myrio.port)")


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
    p.add_argument("--world", choices=("ideal", "realistic", "harsh"),
                   help="how the simulated robot and camera err (default sim.world: "
                        "realistic); ideal is the perfect robot")
    p.add_argument("--out", metavar="DIR",
                   help="where summary.json, ticks.jsonl, tree.json, trajectory.png and "
                        "run.mcap (open it in Foxglove) go (default runs/<scenario>)")
    p.add_argument("--json", action="store_true", help="print only the summary, as JSON")
    p.add_argument("--live", action="store_true",
                   help="serve the run.mcap channels live on 127.0.0.1:<log.live_port> for "
                        "Foxglove (Open connection, Foxglove WebSocket)")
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
    p.add_argument("--seed", type=int, default=1200,
                   help="first arena seed (default 1200: the evaluation block 1200-1399, "
                        "for reported figures; tune on seeds below 1000)")
    p.add_argument("--planner", choices=("optimal", "greedy", "both"), default="optimal")
    p.add_argument("--perception", choices=("render", "model"), default="model",
                   help="default model: the fast geometric perception")
    p.add_argument("--world", choices=("ideal", "realistic", "harsh"),
                   help="how the simulated robot and camera err (default sim.world: "
                        "realistic)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                   help="worker processes (default: one per core)")
    p.add_argument("--out", metavar="DIR",
                   help="write runs.json, histogram.png, worst.png and each run's files")
    p.add_argument("--json", action="store_true", help="print the statistics as JSON")
    _add_config(p)
    p.set_defaults(func=cmd_bench)

    p = sub.add_parser("tree", help="print the mission tree",
                       description="Prints the mission tree; with --status, the statuses of a "
                                   "run's tree.json snapshot.")
    p.add_argument("--ascii", action="store_true", help="ASCII instead of unicode")
    p.add_argument("--status", metavar="FILE", help="tree.json written by 'corral sim --out'")
    p.add_argument("--dot", metavar="FILE", help="write Graphviz dot text (no Graphviz needed)")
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
                                   "quits. Hold a key to move; 0.3 s after the last key "
                                   "press it sends STOP (a dead man's switch). Frames go at "
                                   "run.tick_hz the whole time, STOP first and last, and the "
                                   "status line shows the command and the raw frame values.")
    _add_myrio(p)
    p.add_argument("--speed", type=float, default=0.3,
                   help="command of each key, a fraction of full scale (default 0.3)")
    _add_config(p)
    p.set_defaults(func=cmd_teleop)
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
