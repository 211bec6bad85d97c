"""``corral teleop``: drive the robot by hand from a terminal, with a dead man's switch.

Keys: w/s forward/back, a/d left/right, q/e turn left (counter-clockwise)/right, space STOP,
Esc or Ctrl-C quits. Hold a key to move: the terminal repeats it, and 0.3 s after the last
key press the command is STOP again. Frames go out at ``run.tick_hz`` the whole time,
through the same myRIO client and frame map as ``corral run`` (STOP first, STOP last).
The status line shows what is sent, in robot terms and as the raw frame values, so a
swapped sign in ``myrio.frame`` shows at once.
"""

from __future__ import annotations

import json
import math
import os
import select
import sys
import termios
import threading
import time
import tty
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TextIO

import foxglove
from foxglove.websocket import Capability, Client, ClientChannel, ServerListener, WebSocketServer

from corral.behaviours.blackboard import INITIAL
from corral.transport.client import MyRioClient
from corral.transport.codec import STOP, FrameMap, MotionCommand, encode, raw_values
from corral.trees.runlog import LiveViewError
from corral.trees.runner import CommandFilter, apply_filters

DEAD_MAN_S = 0.3  # no key for this long: STOP
NOTHING_SEEN = dict(INITIAL)  # what the filters read in teleop: no pose, no red balls
QUIT_KEYS = {"\x1b", "\x03"}  # Esc, Ctrl-C


def command_for(key: str, speed: float) -> MotionCommand | None:
    """The command a key asks for (REP 103); STOP for space; None for other keys.

    The command a key asks for (robot terms, REP 103); STOP for space; None for a key
    that is not a driving key.
    """
    motion = {"w": (speed, 0.0, 0.0), "s": (-speed, 0.0, 0.0), "a": (0.0, speed, 0.0),
              "d": (0.0, -speed, 0.0), "q": (0.0, 0.0, speed), "e": (0.0, 0.0, -speed)}
    if key == " ":
        return STOP
    if key.lower() not in motion:
        return None
    forward, left, turn = motion[key.lower()]
    return MotionCommand(forward=forward, left=left, turn=turn)


@dataclass
class DeadMan:
    """The command to send now: the last key's, until ``hold_s`` after it; then STOP.

    Keys come from the terminal and, with ``--live``, from Foxglove's Teleop panel on the
    server's thread: a lock keeps each command with its time.
    """

    hold_s: float = DEAD_MAN_S
    command: MotionCommand = STOP
    pressed_at: float = -1e9
    lock: threading.Lock = field(default_factory=threading.Lock)

    def key(self, cmd: MotionCommand, now: float) -> None:
        """A driving key was pressed at ``now``."""
        with self.lock:
            self.command, self.pressed_at = cmd, now

    def now(self, now: float) -> MotionCommand:
        """The command to send at ``now``: STOP once no key came for the hold time."""
        with self.lock:
            return self.command if now - self.pressed_at <= self.hold_s else STOP


def twist_command(data: bytes, speed: float) -> MotionCommand | None:
    """The command a Teleop panel's ``geometry_msgs/Twist`` (JSON) asks for, or None.

    The panel's values are fractions of full scale here (REP 103: linear.x forward,
    linear.y left, angular.z counter-clockwise), each limited to ``speed``.
    """
    try:
        twist = json.loads(data)
        linear, angular = twist.get("linear", {}), twist.get("angular", {})
        values = [float(linear.get("x", 0.0)), float(linear.get("y", 0.0)),
                  float(angular.get("z", 0.0))]
    except (ValueError, TypeError, AttributeError):
        return None
    if not all(math.isfinite(v) for v in values):
        return None
    forward, left, turn = (max(-speed, min(speed, v)) for v in values)
    return MotionCommand(forward=forward, left=left, turn=turn)


class TeleopPanel(ServerListener):
    """Foxglove's Teleop panel, over the live view's WebSocket, into the dead man's switch."""

    def __init__(self, dead_man: DeadMan, speed: float,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self.dead_man, self.speed, self.clock = dead_man, speed, clock
        self.messages = 0
        self.received = threading.Event()  # set on each command taken (for watchers)

    def on_message_data(self, client: Client, client_channel: ClientChannel,
                        data: bytes) -> None:
        """A Twist from the panel counts as a key press; anything else is ignored."""
        cmd = twist_command(data, self.speed)
        if cmd is not None:
            self.messages += 1
            self.dead_man.key(cmd, self.clock())
            self.received.set()


def serve_panel(dead_man: DeadMan, speed: float, host: str, port: int,
                listener: TeleopPanel | None = None) -> WebSocketServer:
    """The WebSocket Foxglove's Teleop panel publishes to (the only one that takes input).

    A port in use is one line (LiveViewError) naming the address.
    """
    try:
        return foxglove.start_server(name="corral teleop", host=host, port=port,
                                     capabilities=[Capability.ClientPublish],
                                     supported_encodings=["json"],
                                     server_listener=listener or TeleopPanel(dead_man, speed))
    except RuntimeError as exc:
        raise LiveViewError(f"--live: cannot serve on {host}:{port} (log.live_port): "
                            f"{exc}") from None


def status(cmd: MotionCommand, fmap: FrameMap) -> str:
    """What is sent, in robot terms and as the frame's values at the mapped indices."""
    values = raw_values(encode(cmd, fmap))
    raw = " ".join(f"[{i}]={values[i]:+.2f}" for i in (
        fmap.forward_index, fmap.left_index, fmap.turn_index))
    return (f"forward {cmd.forward:+.2f} left {cmd.left:+.2f} turn {cmd.turn:+.2f}  "
            f"| frame {raw}")


def drive(client: MyRioClient, fmap: FrameMap, tick_hz: float, speed: float,
          keys_fd: int, out: TextIO, dead_man: DeadMan | None = None,
          filters: Sequence[CommandFilter] = ()) -> int:
    """The loop: read keys without waiting, send a frame every tick; returns frames sent.

    The commands go through ``filters`` as ``corral run``'s do. Teleop runs no camera, so
    they see no pose and no red balls (the values the mission would have before its first
    frame) and leave the keys' commands as they are.
    """
    dead_man = DeadMan() if dead_man is None else dead_man
    period, sent = 1.0 / tick_hz, 0
    next_tick = time.monotonic()
    shown = ""
    while True:
        now = time.monotonic()
        timeout = max(0.0, next_tick - now)
        if select.select([keys_fd], [], [], timeout)[0]:
            key = os.read(keys_fd, 1).decode(errors="replace")
            if not key or key in QUIT_KEYS:
                return sent
            cmd = command_for(key, speed)
            if cmd is not None:
                dead_man.key(cmd, time.monotonic())
            continue
        cmd, _ = apply_filters(filters, dead_man.now(time.monotonic()), NOTHING_SEEN.get)
        client.send(cmd)
        sent += 1
        next_tick += period
        line = status(cmd, fmap)
        if line != shown:
            out.write("\r" + line + "   ")
            out.flush()
            shown = line


def run(client: MyRioClient, fmap: FrameMap, tick_hz: float, speed: float,
        out: TextIO = sys.stdout, panel: tuple[str, int] | None = None,
        filters: Sequence[CommandFilter] = ()) -> int:
    """Drive from this terminal until Esc or Ctrl-C; the terminal is restored after.

    ``panel`` (host, port) also serves Foxglove's Teleop panel, with the same dead man.
    """
    fd = sys.stdin.fileno()
    saved = termios.tcgetattr(fd)
    dead_man = DeadMan()
    server = None if panel is None else serve_panel(dead_man, speed, *panel)
    out.write("w/s forward/back, a/d left/right, q/e turn left/right, space STOP, "
              "Esc quits\r\n")
    if server is not None:
        out.write(f"Foxglove Teleop panel: ws://{panel[0]}:{server.port} (publish rate at "
                  "least 5 Hz; its speeds are fractions of full scale)\r\n")
    try:
        tty.setraw(fd)
        return drive(client, fmap, tick_hz, speed, fd, out, dead_man, filters)
    finally:
        termios.tcsetattr(fd, termios.TCSADRAIN, saved)
        if server is not None:
            server.stop()
        out.write("\r\n")
