"""The robot's commands: ``corral run``, ``check``, ``teleop``, ``myrio-stub``, and more.

Also ``perceive`` and ``calibrate``, which work on the camera's recordings.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from corral.perception.realsense import CameraError
from corral.trees.args import link_from, live_host, port_number, settings_from, with_overrides
from corral.trees.settings import Settings, SettingsError


def cmd_myrio_stub(args: argparse.Namespace) -> int:
    """``corral myrio-stub``."""
    from corral.transport.stub import serve

    fmap = settings_from(args).myrio.frame
    serve(args.host, port_number("--port", args.port, any_port=True), fmap, sys.stdout,
          count=args.count)
    return 0


def cmd_perceive(args: argparse.Namespace) -> int:
    """``corral perceive``."""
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


def cmd_calibrate(args: argparse.Namespace) -> int:
    """``corral calibrate``."""
    import cv2

    from corral.perception.calibrate import (
        calibrate,
        counts,
        masks_picture,
        overlay_yaml,
        per_frame,
    )
    from corral.perception.realsense import Recording

    settings = settings_from(args)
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


def cmd_check(args: argparse.Namespace) -> int:
    """``corral check``."""
    from corral.perception.realsense import RealSenseCamera, Recording
    from corral.trees.check import Line, camera_lines, first_frames, link_line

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
    for line in lines:
        print(line, flush=True)
    return 1 if any(line.level == "fail" for line in lines) else 0


def cmd_teleop(args: argparse.Namespace) -> int:
    """``corral teleop``."""
    from corral.transport.client import MyRioClient
    from corral.trees import teleop
    from corral.trees.mission import command_filters

    settings = settings_from(args)
    if not 0.0 < args.speed <= 1.0:
        raise SettingsError(f"--speed: expected a fraction of full scale in (0, 1], got "
                            f"{args.speed:g}")
    if not sys.stdin.isatty():
        raise SettingsError("corral teleop: needs a terminal to read keys from (stdin is not "
                            "one)")
    link = link_from(settings, args)
    panel = (live_host(args), settings.log.live_port) if args.live else None
    print(f"teleop: myRIO at {link.host}:{link.port}, speed {args.speed:g}, frames at "
          f"{settings.run.tick_hz:g} Hz; STOP when a key is let go", flush=True)
    client = MyRioClient(link).start()
    try:
        sent = teleop.run(client, link.frame, settings.run.tick_hz, args.speed,
                          settings.teleop, panel=panel, filters=command_filters(settings))
    finally:
        client.close()  # STOP last
    print(f"teleop: {sent} frames sent; the last was STOP", flush=True)
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    """``corral run``."""
    import signal
    import time

    from corral.perception.feed import FrameFeed
    from corral.perception.realsense import RealSenseCamera, Replay
    from corral.transport.client import MyRioClient
    from corral.trees.robot import RobotLoop
    from corral.trees.runlog import RunLog
    from corral.trees.ticklog import run_record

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


def cmd_calibrate_drive(args: argparse.Namespace) -> int:
    """``corral calibrate-drive``."""
    from corral.trees import calibrate_drive

    settings = with_overrides(settings_from(args), args)
    out = Path(args.out) if args.out else None
    if out is not None and not out.parent.is_dir():  # before anything moves
        raise SettingsError(f"--out {out}: no such folder: {out.parent}")
    configured = settings.behaviours.drive
    if args.sim:
        print(f"calibrate-drive: simulated robot of arena {args.seed}, {settings.sim.world} "
              f"world, {settings.calibrate_drive.sim_start_x_m:g} m in front of the basket",
              flush=True)
        test = calibrate_drive.run_in_sim(settings, args.seed)
    else:
        test = _calibrate_drive_on_robot(settings, args)
    print("\n".join(calibrate_drive.report(test, configured)))
    if out is not None:
        calibrate_drive.write_overlay(out, test.fit)
        print(f"wrote {out} (use it with --config)")
    return 0


def _calibrate_drive_on_robot(settings: Settings, args: argparse.Namespace) -> object:
    import time

    from corral.perception.feed import FrameFeed
    from corral.perception.realsense import RealSenseCamera, Replay
    from corral.transport.client import MyRioClient
    from corral.trees import calibrate_drive
    from corral.trees.robot import RobotLoop

    link = link_from(settings, args)
    source: RealSenseCamera | Replay
    if args.camera:
        source = Replay(args.camera)
        print("calibrate-drive: a recording does not follow the commands: use it to try the "
              "pipeline, not for figures", flush=True)
    else:
        source = RealSenseCamera(settings.camera, wait_ms=int(settings.run.camera_wait_s * 1000),
                                 lost_s=settings.run.camera_lost_s)
    print(f"calibrate-drive: camera {source.describe()}; myRIO {link.host}:{link.port}; the "
          "robot moves about in front of the basket. Any key stops it.", flush=True)
    client = MyRioClient(link).start()
    feed = FrameFeed(source.frames(), time.monotonic).start()
    try:
        with calibrate_drive.any_key_stops(sys.stdin) as pressed:
            return calibrate_drive.run_on_robot(
                settings, lambda **kw: RobotLoop(settings, feed, client, filters=(), **kw),
                pressed)
    finally:
        feed.close()
        client.close()  # STOP last
        source.close()
