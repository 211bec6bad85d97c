"""The bring-up tools against their goals, in real time on this machine.

- ``corral teleop`` in a pseudo-terminal against a TCP listener that timestamps each
  frame: each key held for a moment (the terminal's auto-repeat, every 50 ms), then let
  go. Measured: the time from the last key press to the first STOP frame (goal ≤ 0.4 s),
  the frame rate on the wire (goal ≥ 20 Hz), each key moving only its own index, and the
  first and last frames STOP.
- ``corral check`` with nothing listening at the myRIO's address: the time until it
  prints its failing link line (goal ≤ 5 s).

    python benchmarks/bench_bringup.py
"""

from __future__ import annotations

import os
import socket
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from corral.transport.codec import STOP, decode, raw_values, recv_frame  # noqa: E402
from corral.trees.settings import load_settings  # noqa: E402
from tests.command import CORRAL  # noqa: E402

KEYS = (("w", "forward", 1), ("s", "forward", -1), ("a", "left", 1), ("d", "left", -1),
        ("q", "turn", 1), ("e", "turn", -1))


def teleop() -> None:
    fmap = load_settings().myrio.frame
    server = socket.create_server(("127.0.0.1", 0))
    frames: list[tuple[float, bytes]] = []

    def read() -> None:
        conn, _ = server.accept()
        with conn:
            while (data := recv_frame(conn)) is not None:
                frames.append((time.monotonic(), data))
    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    master, slave = os.openpty()
    proc = subprocess.Popen([*CORRAL, "teleop", "--myrio",
                             f"127.0.0.1:{server.getsockname()[1]}", "--speed", "0.4"],
                            stdin=slave, stdout=slave, stderr=slave, close_fds=True)
    os.close(slave)
    threading.Thread(target=lambda: _drain(master), daemon=True).start()
    while not frames:
        time.sleep(0.01)
    delays, wrong = [], 0
    index = {"forward": fmap.forward_index, "left": fmap.left_index, "turn": fmap.turn_index}
    sign = {"forward": fmap.forward_sign, "left": fmap.left_sign, "turn": fmap.turn_sign}
    for key, axis, direction in KEYS:
        for _ in range(10):  # held: the terminal repeats the key every 50 ms
            last_press = time.monotonic()
            os.write(master, key.encode())
            time.sleep(0.05)
        time.sleep(0.6)  # let go
        after = [(t, d) for t, d in frames if t >= last_press]
        stop_at = next(t for t, d in after if decode(d, fmap) == STOP)
        delays.append(stop_at - last_press)
        moving = [raw_values(d) for t, d in frames if last_press - 0.5 <= t <= last_press
                  and decode(d, fmap) != STOP]
        for raw in moving:
            ok = abs(raw[index[axis]] - 0.4 * direction * sign[axis]) < 1e-6 and all(
                v == 0.0 for i, v in enumerate(raw) if i != index[axis])
            wrong += not ok
    os.write(master, b"\x1b")
    proc.wait(timeout=30)
    reader.join(10)
    os.close(master)
    span = frames[-1][0] - frames[0][0]
    gaps = [b[0] - a[0] for a, b in zip(frames, frames[1:], strict=False)]
    print(f"teleop: {len(frames)} frames in {span:.2f} s = {len(frames) / span:.1f} Hz "
          f"(goal ≥ 20 Hz); longest gap {1000 * max(gaps):.0f} ms")
    print(f"teleop: last key → first STOP: median {1000 * statistics.median(delays):.0f} ms, "
          f"max {1000 * max(delays):.0f} ms over {len(delays)} keys (goal ≤ 400 ms)")
    print(f"teleop: frames moving another index or with the wrong sign: {wrong}; first frame "
          f"STOP: {decode(frames[0][1], fmap) == STOP}; last frame STOP: "
          f"{decode(frames[-1][1], fmap) == STOP}")


def _drain(fd: int) -> None:
    try:
        while os.read(fd, 4096):
            pass
    except OSError:
        pass


def check_without_listener() -> None:
    with socket.create_server(("127.0.0.1", 0)) as gone:
        port = gone.getsockname()[1]
    started = time.monotonic()
    proc = subprocess.Popen([*CORRAL, "check", "--myrio",
                             f"127.0.0.1:{port}"], stdout=subprocess.PIPE, text=True)
    seen = None
    for line in proc.stdout:  # type: ignore[union-attr]
        if " link: " in line:
            seen = time.monotonic() - started
            print(f"check: {line.strip()}")
            break
    proc.wait(timeout=60)
    print(f"check: the failing link line after {seen:.2f} s (goal ≤ 5 s), exit "
          f"{proc.returncode}")


if __name__ == "__main__":
    teleop()
    check_without_listener()
