"""``corral teleop`` in a real terminal (a pseudo-terminal) against a TCP listener: each key
moves only its own frame index with the sign the frame map says, the dead man's switch
brings STOP back with no key, and the first and last frames are STOP."""

from __future__ import annotations

import os
import socket
import subprocess
import threading
import time

import pytest

from corral.transport.codec import FRAME_BYTES, STOP, decode, raw_values, recv_frame
from corral.trees.run.teleop import DeadMan, KeyReader, command_for, kitty_supported
from tests.command import CORRAL


class Frames:
    """Every frame the listener receives, with its arrival, for the test to wait on."""

    def __init__(self, server: socket.socket) -> None:
        self.frames: list[tuple[float, bytes]] = []
        self.done = False
        self.cond = threading.Condition()
        self.thread = threading.Thread(target=self._read, args=(server,), daemon=True)
        self.thread.start()

    def _read(self, server: socket.socket) -> None:
        conn, _ = server.accept()
        with conn:
            while (data := recv_frame(conn)) is not None:
                with self.cond:
                    self.frames.append((time.monotonic(), data))
                    self.cond.notify_all()
        with self.cond:
            self.done = True
            self.cond.notify_all()

    def wait_for(self, test, start: int = 0) -> int:
        """The index of the first frame from ``start`` on that passes ``test``."""
        with self.cond:
            while True:
                for i in range(start, len(self.frames)):
                    if test(self.frames[i][1]):
                        return i
                assert not self.done, "the connection closed first"
                assert self.cond.wait(30), "no such frame came"


def test_keys_map_to_commands():
    assert command_for("w", 0.3).forward == 0.3 and command_for("e", 0.3).turn == -0.3
    assert command_for("a", 0.5).left == 0.5 and command_for(" ", 0.3) == STOP
    assert command_for("x", 0.3) is None


TICK_S = 1 / 40  # run.tick_hz


def _held(settings, delay_s, repeat_s=1 / 30, held_s=2.0, events=None):
    """A key held as a terminal repeats it: one press, ``delay_s``, then a repeat every
    ``repeat_s`` until ``held_s``; the dead man's command sampled at every tick after, on a
    clock the test drives. (press times, ticks as (time, command))."""
    dead = DeadMan.of(settings.teleop)
    w = command_for("w", 0.3)
    presses = [0.0] + [delay_s + k * repeat_s for k in range(int((held_s - delay_s) / repeat_s))]
    ticks, k = [], 0
    for n in range(int((held_s + 1.5) / TICK_S)):
        now = n * TICK_S
        while k < len(presses) and presses[k] <= now:
            dead.key(w, presses[k], "press" if events is None else events(k))
            k += 1
        ticks.append((now, dead.now(now)))
    return presses, ticks


@pytest.mark.parametrize("delay_s", [0.5, 0.66])
def test_a_held_key_never_stops_and_stops_soon_after_its_last_repeat(settings, delay_s):
    """The issue's goal: a 0.5 s or 0.66 s autorepeat delay, then 30 Hz repeats: no STOP
    while held; STOP within 0.4 s of the last repeat."""
    presses, ticks = _held(settings, delay_s)
    assert all(cmd != STOP for t, cmd in ticks if t <= presses[-1])
    stopped = next(t for t, cmd in ticks if t > presses[-1] and cmd == STOP)
    assert stopped - presses[-1] <= 0.4


def test_a_single_tap_stops_within_the_autorepeat_allowance(settings):
    presses, ticks = _held(settings, delay_s=10.0, held_s=0.0)  # one press, no repeat
    assert presses == [0.0]
    stopped = next(t for t, cmd in ticks if cmd == STOP)
    assert settings.teleop.repeat_delay_s <= stopped <= 0.8


def test_a_release_stops_at_once_and_a_repeat_event_keeps_it_going(settings):
    dead = DeadMan.of(settings.teleop)
    w, a = command_for("w", 0.3), command_for("a", 0.3)
    dead.key(w, 0.0, "press")
    dead.key(w, 0.5, "repeat")
    assert dead.now(0.6) == w and dead.now(0.5 + settings.teleop.repeat_timeout_s + 0.01) == STOP
    dead.key(w, 1.0, "press")
    dead.key(a, 1.1, "release")  # another key's release leaves the held one alone
    assert dead.now(1.2) == w
    dead.key(w, 1.3, "release")
    assert dead.now(1.3) == STOP


def test_the_key_reader_takes_plain_bytes_and_kitty_events():
    assert KeyReader().feed(b"wq ") == [("w", "press"), ("q", "press"), (" ", "press")]
    kitty = KeyReader(kitty=True)
    assert kitty.feed(b"\x1b[119u\x1b[119;1:2u\x1b[1") == [("w", "press"), ("w", "repeat")]
    assert kitty.feed(b"19;1:3u") == [("w", "release")]  # a sequence split across reads
    assert kitty.feed(b"\x1b[27u\x1b[99;5u") == [("\x1b", "press"), ("\x03", "press")]
    assert kitty.feed(b"\x1b[A") == []  # an arrow key: not a driving key


def test_the_kitty_protocol_is_used_only_where_the_terminal_answers_it():
    assert kitty_supported(b"\x1b[?0u\x1b[?62;22c")
    assert not kitty_supported(b"\x1b[?62;22c")  # device attributes only
    assert not kitty_supported(b"")


@pytest.mark.skipif(not hasattr(os, "openpty"), reason="needs a pseudo-terminal")
def test_teleop_in_a_terminal_drives_each_axis_and_stops_by_itself(settings, listener):
    fmap = settings.myrio.frame
    frames = Frames(listener)
    port = listener.getsockname()[1]
    master, slave = os.openpty()
    proc = subprocess.Popen([*CORRAL, "teleop", "--myrio",
                             f"127.0.0.1:{port}", "--speed", "0.4"],
                            stdin=slave, stdout=slave, stderr=slave, close_fds=True)
    os.close(slave)
    screen: list[bytes] = []
    drain = threading.Thread(target=lambda: _drain(master, screen), daemon=True)
    drain.start()
    try:
        first = frames.wait_for(lambda d: True)
        assert decode(frames.frames[first][1], fmap) == STOP  # STOP first
        index = {"forward": fmap.forward_index, "left": fmap.left_index,
                 "turn": fmap.turn_index}
        sign = {"forward": fmap.forward_sign, "left": fmap.left_sign, "turn": fmap.turn_sign}
        at = first
        for key, axis, value in (("w", "forward", 0.4), ("s", "forward", -0.4),
                                 ("a", "left", 0.4), ("d", "left", -0.4),
                                 ("q", "turn", 0.4), ("e", "turn", -0.4)):
            os.write(master, key.encode())
            moving = frames.wait_for(lambda d: decode(d, fmap) != STOP, at)
            raw = raw_values(frames.frames[moving][1])
            assert raw[index[axis]] == pytest.approx(sign[axis] * value), (key, raw)
            assert all(v == 0.0 for i, v in enumerate(raw) if i != index[axis]), (key, raw)
            # no more keys: the dead man's switch brings STOP back by itself
            at = frames.wait_for(lambda d: decode(d, fmap) == STOP, moving)
        os.write(master, b"\x1b")  # Esc
        assert proc.wait(timeout=30) == 0
        frames.thread.join(30)
    finally:
        proc.kill()
        os.close(master)
    assert frames.done and decode(frames.frames[-1][1], fmap) == STOP  # STOP last
    assert all(len(d) == FRAME_BYTES for _, d in frames.frames)
    assert b"frame [1]=" in b"".join(screen)  # the raw values are shown


def _drain(fd: int, into: list[bytes]) -> None:
    """Read the terminal's output, so the program never blocks writing to it."""
    try:
        while chunk := os.read(fd, 4096):
            into.append(chunk)
    except OSError:
        pass


def test_foxglove_teleop_panel_drives_through_the_same_dead_man():
    """A Twist from Foxglove's Teleop panel (client publish over the live WebSocket) is a
    key press: its command is sent, limited to --speed, and STOP follows the hold time."""
    import json
    import struct

    import websockets.sync.client as ws_client

    from corral.transport.codec import STOP, MotionCommand
    from corral.trees.run.teleop import DeadMan, TeleopPanel, serve_panel
    from corral.trees.settings import load_settings

    now = [100.0]
    dead_man = DeadMan.of(load_settings().teleop)
    listener = TeleopPanel(dead_man, 0.5, clock=lambda: now[0])
    server = serve_panel(dead_man, 0.5, "127.0.0.1", 0, listener)
    try:
        with ws_client.connect(f"ws://127.0.0.1:{server.port}",
                               subprotocols=["foxglove.sdk.v1"]) as ws:
            assert json.loads(ws.recv())["op"] == "serverInfo"
            ws.send(json.dumps({"op": "advertise", "channels": [
                {"id": 1, "topic": "/cmd_vel", "encoding": "json",
                 "schemaName": "geometry_msgs/Twist"}]}))
            twist = {"linear": {"x": 0.9, "y": 0.0, "z": 0.0},
                     "angular": {"x": 0.0, "y": 0.0, "z": -0.2}}
            ws.send(bytes([1]) + struct.pack("<I", 1) + json.dumps(twist).encode())
            assert listener.received.wait(5.0)
    finally:
        server.stop()
    assert dead_man.now(100.0) == MotionCommand(forward=0.5, turn=-0.2)  # limited to --speed
    assert dead_man.now(100.0 + dead_man.panel_hold_s - 0.01) != STOP
    assert dead_man.now(100.0 + dead_man.panel_hold_s + 0.01) == STOP


def test_a_malformed_twist_is_ignored():
    from corral.trees.run.teleop import twist_command
    assert twist_command(b"not json", 0.3) is None
    assert twist_command(b'{"linear": {"x": "nan"}}', 0.3) is None
    assert twist_command(b'{"linear": {"x": -2}, "angular": {"z": 0.1}}', 0.3).forward == -0.3
