"""``corral teleop``: the robot driven by hand from a terminal (trees/run/teleop.py)."""

from __future__ import annotations

import argparse
import sys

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
    """``corral teleop``'s options."""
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
    add_myrio(p)
    p.add_argument("--speed", type=float, default=0.3,
                   help="command of each key, a fraction of full scale (default 0.3)")
    p.add_argument("--live", action="store_true",
                   help="also take Foxglove's Teleop panel (geometry_msgs/Twist, JSON) on "
                        "127.0.0.1:<log.live_port>, with the same dead man's switch")
    add_live_host(p)
    add_config(p)
    p.set_defaults(func=handle)


def handle(args: argparse.Namespace) -> int:
    """Drives the robot from the keys until Esc or Ctrl-C; STOP first and last."""
    from corral.transport.client import MyRioClient
    from corral.trees.mission import command_filters
    from corral.trees.run import teleop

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
