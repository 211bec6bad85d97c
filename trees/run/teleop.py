"""``corral teleop``: drive the robot by hand from a terminal, with a dead man's switch.

Keys: w/s forward/back, a/d left/right, q/e turn left (counter-clockwise)/right, space STOP,
Esc or Ctrl-C quits. Hold a key to move. A terminal repeats a held key only after its
autorepeat delay (660 ms on X11, about 500 ms on GNOME and macOS), then every 30-40 ms, so
the dead man's switch holds a first press for ``teleop.repeat_delay_s`` and, once repeats
come, stops ``teleop.repeat_timeout_s`` after the last one. A terminal that speaks the
kitty keyboard protocol reports releases too: the command stops the moment the key is let
go. Frames go out at ``run.tick_hz`` the whole time, through the same myRIO client and
frame map as ``corral run`` (STOP first, STOP last). The status line shows what is sent,
in robot terms and as the raw frame values, so a swapped sign in ``myrio.frame`` shows at
once.
"""

from __future__ import annotations

import json
import math
import os
import re
import select
import sys
import termios
import threading
import time
import tty
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Literal, TextIO

import foxglove
from foxglove.websocket import Capability, Client, ServerListener, WebSocketServer

from corral.behaviours.blackboard import INITIAL
from corral.transport.client import MyRioClient
from corral.transport.codec import STOP, FrameMap, MotionCommand, encode, raw_values
from corral.trees.logs.runlog import LiveViewError
from corral.trees.runner import CommandFilter, apply_filters

NOTHING_SEEN = dict(INITIAL)  # what the filters read in teleop: no pose, no red balls
QUIT_KEYS = {"\x1b", "\x03"}  # Esc, Ctrl-C
# The kitty keyboard protocol: disambiguate (1), report event types (2), all keys as
# escape codes (8, which plain-text keys need for their repeat and release events).
KITTY_FLAGS = 1 | 2 | 8
KITTY_QUERY = b"\x1b[?u\x1b[c"  # the flags now, then the primary device attributes
KITTY_PUSH, KITTY_POP = f"\x1b[>{KITTY_FLAGS}u".encode(), b"\x1b[<u"
Event = Literal["press", "repeat", "release", "panel"]


@dataclass(frozen=True)
class TeleopSettings:
    """Config key ``teleop``: the dead man's switch of ``corral teleop``."""

    repeat_delay_s: float = field(metadata={"range": (0.05, 3.0)})
    repeat_timeout_s: float = field(metadata={"range": (0.05, 1.0)})
    panel_timeout_s: float = field(metadata={"range": (0.05, 2.0)})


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
    """The command to send now: the last key's while it is held; then STOP.

    A key's first press holds for ``first_hold_s`` (longer than the terminal's autorepeat
    delay); a repeat (the same key again while held, or a repeat event) for
    ``repeat_hold_s``; a release event of the held key stops at once. Foxglove's Teleop
    panel publishes at its own rate and holds for ``panel_hold_s``. Keys come from the
    terminal and the panel's server thread: a lock keeps each command with its times.
    """

    first_hold_s: float
    repeat_hold_s: float
    panel_hold_s: float
    command: MotionCommand = STOP
    pressed_at: float = -1e9
    hold_s: float = 0.0
    lock: threading.Lock = field(default_factory=threading.Lock)

    @classmethod
    def of(cls, settings: TeleopSettings) -> DeadMan:
        """The switch with the configured holds."""
        return cls(settings.repeat_delay_s, settings.repeat_timeout_s, settings.panel_timeout_s)

    def key(self, cmd: MotionCommand, now: float, event: Event = "press") -> None:
        """A driving key's ``event`` at ``now`` (a plain terminal gives presses only)."""
        with self.lock:
            if event == "release":
                if cmd == self.command:
                    self.command, self.pressed_at = STOP, now
                return
            held = cmd == self.command and now - self.pressed_at <= self.hold_s
            self.hold_s = {"panel": self.panel_hold_s, "repeat": self.repeat_hold_s}.get(
                event, self.repeat_hold_s if held else self.first_hold_s)
            self.command, self.pressed_at = cmd, now

    def now(self, now: float) -> MotionCommand:
        """The command to send at ``now``: STOP once the hold ran out."""
        with self.lock:
            return self.command if now - self.pressed_at <= self.hold_s else STOP


@dataclass
class KeyReader:
    """Bytes from the terminal to (key, event) pairs, plain or in the kitty protocol.

    Plain bytes are presses of their characters. ``ESC [ code[:…] [; mods[:event] …] u`` is
    a kitty key event: 1 press, 2 repeat, 3 release; Ctrl-C comes as code 99 with the Ctrl
    modifier. A sequence split across reads waits for its end.
    """

    kitty: bool = False
    pending: bytes = b""

    def feed(self, data: bytes) -> list[tuple[str, Event]]:
        """The key events in ``data`` (with what an earlier read left unfinished)."""
        buf, events = self.pending + data, []
        while buf:
            if self.kitty and buf.startswith(b"\x1b["):
                end = next((k for k in range(2, len(buf)) if 0x40 <= buf[k] <= 0x7E), None)
                if end is None:
                    break  # the rest comes with the next read
                sequence, buf = buf[2:end + 1], buf[end + 1:]
                if sequence.endswith(b"u") and sequence[:1].isdigit():
                    events.append(_kitty_event(sequence[:-1].decode(errors="replace")))
                continue
            events.append((buf[:1].decode(errors="replace"), "press"))
            buf = buf[1:]
        self.pending = buf
        return events


def _kitty_event(params: str) -> tuple[str, Event]:
    """(key, event) of a kitty ``CSI … u`` sequence's parameters."""
    fields = params.split(";")
    code = int(fields[0].split(":")[0] or 0)
    mods, _, kind = (fields[1] if len(fields) > 1 else "1").partition(":")
    ctrl = (int(mods or 1) - 1) & 4
    key = "\x03" if ctrl and code in (ord("c"), ord("C")) else chr(code)
    event: Event = "repeat" if kind == "2" else "release" if kind == "3" else "press"
    return key, event


def kitty_supported(reply: bytes) -> bool:
    """Whether the terminal's answer to KITTY_QUERY holds the flags reply (``CSI ? n u``).

    A terminal without the protocol answers the device attributes query only.
    """
    return re.search(rb"\x1b\[\?\d+u", reply) is not None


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

    def on_message_data(self, client: Client, client_channel_id: int, data: bytes) -> None:
        """A Twist from the panel counts as a key press; anything else is ignored."""
        cmd = twist_command(data, self.speed)
        if cmd is not None:
            self.messages += 1
            self.dead_man.key(cmd, self.clock(), "panel")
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


def take_keys(reader: KeyReader, data: bytes, dead_man: DeadMan, speed: float) -> bool:
    """Gives the driving keys in ``data`` to the dead man's switch; True on a quit key."""
    for key, event in reader.feed(data):
        if key in QUIT_KEYS:
            return True
        if (cmd := command_for(key, speed)) is not None:
            dead_man.key(cmd, time.monotonic(), event)
    return False


def drive(client: MyRioClient, fmap: FrameMap, tick_hz: float, speed: float,
          keys_fd: int, out: TextIO, dead_man: DeadMan,
          filters: Sequence[CommandFilter] = (), reader: KeyReader | None = None) -> int:
    """The loop: read keys without waiting, send a frame every tick; returns frames sent.

    The commands go through ``filters`` as ``corral run``'s do. Teleop runs no camera, so
    they see no pose and no red balls (the values the mission would have before its first
    frame) and leave the keys' commands as they are.
    """
    reader = KeyReader() if reader is None else reader
    period, sent = 1.0 / tick_hz, 0
    next_tick = time.monotonic()
    shown = ""
    while True:
        now = time.monotonic()
        timeout = max(0.0, next_tick - now)
        if select.select([keys_fd], [], [], timeout)[0]:
            data = os.read(keys_fd, 64)
            if not data or take_keys(reader, data, dead_man, speed):
                return sent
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


REPLY = re.compile(rb"\x1b\[\?[\d;]*[uc]")  # the terminal's answers to KITTY_QUERY


def ask_kitty(fd: int, out: TextIO, idle: Callable[[], None], period_s: float,
              wait_s: float = 0.3) -> tuple[bool, bytes]:
    """Whether the terminal on ``fd`` speaks the kitty keyboard protocol (it is then on).

    The query goes with a device attributes query that every terminal answers, so a
    terminal without the protocol answers at once, and a silent one costs ``wait_s``;
    meanwhile ``idle`` is called every ``period_s`` (STOP keeps going out). Also returns
    the keys typed meanwhile, which are not lost.
    """
    out.write(KITTY_QUERY.decode())
    out.flush()
    reply, deadline = b"", time.monotonic() + wait_s
    while not re.search(rb"\x1b\[\?[\d;]*c", reply):
        left = deadline - time.monotonic()
        if left <= 0:
            break
        if not select.select([fd], [], [], min(left, period_s))[0]:
            idle()
            continue
        chunk = os.read(fd, 64)
        if not chunk:
            break
        reply += chunk
    typed = REPLY.sub(b"", reply)
    if not kitty_supported(reply):
        return False, typed
    out.write(KITTY_PUSH.decode())
    out.flush()
    return True, typed


def run(client: MyRioClient, fmap: FrameMap, tick_hz: float, speed: float,
        settings: TeleopSettings, out: TextIO = sys.stdout,
        panel: tuple[str, int] | None = None, filters: Sequence[CommandFilter] = ()) -> int:
    """Drive from this terminal until Esc or Ctrl-C; the terminal is restored after.

    ``panel`` (host, port) also serves Foxglove's Teleop panel, with the same dead man.
    """
    fd = sys.stdin.fileno()
    saved = termios.tcgetattr(fd)
    dead_man = DeadMan.of(settings)
    server = None if panel is None else serve_panel(dead_man, speed, *panel)
    out.write("w/s forward/back, a/d left/right, q/e turn left/right, space STOP, "
              "Esc quits\r\n")
    if server is not None and panel is not None:
        out.write(f"Foxglove Teleop panel: ws://{panel[0]}:{server.port} (publish rate at "
                  "least 5 Hz; its speeds are fractions of full scale)\r\n")
    kitty = False
    try:
        tty.setraw(fd)
        kitty, typed = ask_kitty(fd, out, lambda: client.send(STOP), 1.0 / tick_hz)
        out.write("key releases: reported (kitty keyboard protocol): STOP on release\r\n"
                   if kitty else f"key releases: not reported by this terminal: a key's "
                   f"first press holds {settings.repeat_delay_s:g} s, its repeats "
                   f"{settings.repeat_timeout_s:g} s\r\n")
        reader = KeyReader(kitty=kitty)
        if take_keys(reader, typed, dead_man, speed):  # typed while the terminal was asked
            return 0
        return drive(client, fmap, tick_hz, speed, fd, out, dead_man, filters, reader)
    finally:
        if kitty:
            out.write(KITTY_POP.decode())
        termios.tcsetattr(fd, termios.TCSADRAIN, saved)
        if server is not None:
            server.stop()
        out.write("\r\n")
