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
from corral.trees.teleop import DeadMan, command_for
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


def test_keys_map_to_commands_and_the_dead_man_lets_go():
    assert command_for("w", 0.3).forward == 0.3 and command_for("e", 0.3).turn == -0.3
    assert command_for("a", 0.5).left == 0.5 and command_for(" ", 0.3) == STOP
    assert command_for("x", 0.3) is None
    dead = DeadMan(hold_s=0.3)
    dead.key(command_for("w", 0.3), now=10.0)
    assert dead.now(10.29).forward == 0.3 and dead.now(10.31) == STOP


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
    from corral.trees.teleop import DEAD_MAN_S, DeadMan, TeleopPanel, serve_panel

    now = [100.0]
    dead_man = DeadMan()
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
    assert dead_man.now(100.0 + DEAD_MAN_S + 0.01) == STOP


def test_a_malformed_twist_is_ignored():
    from corral.trees.teleop import twist_command
    assert twist_command(b"not json", 0.3) is None
    assert twist_command(b'{"linear": {"x": "nan"}}', 0.3) is None
    assert twist_command(b'{"linear": {"x": -2}, "angular": {"z": 0.1}}', 0.3).forward == -0.3
