"""``corral teleop``: drive the robot by hand from a terminal, with a dead man's switch.

Keys: w/s forward/back, a/d left/right, q/e turn left (counter-clockwise)/right, space STOP,
Esc or Ctrl-C quits. Hold a key to move: the terminal repeats it, and 0.3 s after the last
key press the command is STOP again. Frames go out at ``run.tick_hz`` the whole time,
through the same myRIO client and frame map as ``corral run`` (STOP first, STOP last).
The status line shows what is sent, in robot terms and as the raw frame values, so a
swapped sign in ``myrio.frame`` shows at once.
"""

from __future__ import annotations

import os
import select
import sys
import termios
import time
import tty
from dataclasses import dataclass
from typing import TextIO

from transport.client import MyRioClient
from transport.codec import STOP, FrameMap, MotionCommand, encode, raw_values

DEAD_MAN_S = 0.3  # no key for this long: STOP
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
    """The command to send now: the last key's, until ``hold_s`` after it; then STOP."""

    hold_s: float = DEAD_MAN_S
    command: MotionCommand = STOP
    pressed_at: float = -1e9

    def key(self, cmd: MotionCommand, now: float) -> None:
        """A driving key was pressed at ``now``."""
        self.command, self.pressed_at = cmd, now

    def now(self, now: float) -> MotionCommand:
        """The command to send at ``now``: STOP once no key came for the hold time."""
        return self.command if now - self.pressed_at <= self.hold_s else STOP


def status(cmd: MotionCommand, fmap: FrameMap) -> str:
    """What is sent, in robot terms and as the frame's values at the mapped indices."""
    values = raw_values(encode(cmd, fmap))
    raw = " ".join(f"[{i}]={values[i]:+.2f}" for i in (
        fmap.forward_index, fmap.left_index, fmap.turn_index))
    return (f"forward {cmd.forward:+.2f} left {cmd.left:+.2f} turn {cmd.turn:+.2f}  "
            f"| frame {raw}")


def drive(client: MyRioClient, fmap: FrameMap, tick_hz: float, speed: float,
          keys_fd: int, out: TextIO) -> int:
    """The loop: read keys without waiting, send a frame every tick; returns frames sent."""
    dead_man, period, sent = DeadMan(), 1.0 / tick_hz, 0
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
        cmd = dead_man.now(time.monotonic())
        client.send(cmd)
        sent += 1
        next_tick += period
        line = status(cmd, fmap)
        if line != shown:
            out.write("\r" + line + "   ")
            out.flush()
            shown = line


def run(client: MyRioClient, fmap: FrameMap, tick_hz: float, speed: float,
        out: TextIO = sys.stdout) -> int:
    """Drive from this terminal until Esc or Ctrl-C; the terminal is restored after."""
    fd = sys.stdin.fileno()
    saved = termios.tcgetattr(fd)
    out.write("w/s forward/back, a/d left/right, q/e turn left/right, space STOP, "
              "Esc quits\r\n")
    try:
        tty.setraw(fd)
        return drive(client, fmap, tick_hz, speed, fd, out)
    finally:
        termios.tcsetattr(fd, termios.TCSADRAIN, saved)
        out.write("\r\n")
