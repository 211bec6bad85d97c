"""The bring-up tools against their goals, in real time on this machine.

- ``corral teleop`` in a pseudo-terminal against a TCP listener that timestamps each
  frame. Each key is held as a real terminal repeats it: one press, the autorepeat delay
  (0.5 s, as GNOME and macOS, and 0.66 s, as X11), then a repeat every 33 ms (30 Hz) for
  1.5 s; then let go. Then each key is tapped once. Measured: STOP frames while a key is
  held (goal 0), the time from the last repeat to the first STOP frame (goal ≤ 0.4 s),
  from a single tap to STOP (goal ≤ 0.8 s), the frame rate on the wire (goal ≥ 20 Hz),
  each key moving only its own index, and the first and last frames STOP.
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

from goals import Goals  # noqa: E402

from corral.transport.codec import STOP, decode, raw_values, recv_frame  # noqa: E402
from corral.trees.settings import load_settings  # noqa: E402
from tests.command import CORRAL  # noqa: E402

KEYS = (("w", "forward", 1), ("s", "forward", -1), ("a", "left", 1), ("d", "left", -1),
        ("q", "turn", 1), ("e", "turn", -1))


def teleop(goals: Goals) -> None:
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
    time.sleep(1.0)  # teleop asks the terminal about the kitty protocol first (0.3 s here)
    delays, taps, wrong, held_stops = {0.5: [], 0.66: []}, [], 0, {0.5: 0, 0.66: 0}
    index = {"forward": fmap.forward_index, "left": fmap.left_index, "turn": fmap.turn_index}
    sign = {"forward": fmap.forward_sign, "left": fmap.left_sign, "turn": fmap.turn_sign}
    for delay in (0.5, 0.66):
        for key, axis, direction in KEYS:
            first = _press(master, key)
            time.sleep(delay)  # the terminal's autorepeat delay
            repeats_end = time.monotonic() + 1.5
            while time.monotonic() < repeats_end:  # then a repeat every 33 ms
                last_press = _press(master, key)
                time.sleep(1 / 30)
            time.sleep(0.9)  # let go
            held = [d for t, d in frames if first + 0.05 <= t <= last_press]
            held_stops[delay] += sum(decode(d, fmap) == STOP for d in held)
            stop_at = next(t for t, d in frames if t >= last_press and decode(d, fmap) == STOP)
            delays[delay].append(stop_at - last_press)
            for raw in (raw_values(d) for d in held if decode(d, fmap) != STOP):
                ok = abs(raw[index[axis]] - 0.4 * direction * sign[axis]) < 1e-6 and all(
                    v == 0.0 for i, v in enumerate(raw) if i != index[axis])
                wrong += not ok
    for key, _, _ in KEYS:  # a single tap each
        tapped = _press(master, key)
        time.sleep(1.2)
        moved = [t for t, d in frames if t >= tapped and decode(d, fmap) != STOP]
        taps.append(next(t for t, d in frames if moved and t > moved[0]
                         and decode(d, fmap) == STOP) - tapped)
    os.write(master, b"\x1b")
    proc.wait(timeout=30)
    reader.join(10)
    os.close(master)
    span = frames[-1][0] - frames[0][0]
    gaps = [b[0] - a[0] for a, b in zip(frames, frames[1:], strict=False)]
    rate = len(frames) / span
    print(f"teleop: {len(frames)} frames in {span:.2f} s = {rate:.1f} Hz "
          f"(goal ≥ 20 Hz: {goals.check(rate >= 20, 'teleop ≥ 20 Hz')}); longest gap "
          f"{1000 * max(gaps):.0f} ms")
    for delay in (0.5, 0.66):
        print(f"teleop, a held key with a {delay:g} s autorepeat delay, then 30 Hz: STOP frames "
              f"while held {held_stops[delay]} (goal 0: "
              f"{goals.check(held_stops[delay] == 0, f'no STOP while held ({delay:g} s)')}); "
              f"last repeat → first STOP: median "
              f"{1000 * statistics.median(delays[delay]):.0f} ms, max "
              f"{1000 * max(delays[delay]):.0f} ms over {len(delays[delay])} keys "
              f"(goal ≤ 400 ms: {goals.check(max(delays[delay]) <= 0.4, 'release ≤ 400 ms')})")
    print(f"teleop: a single tap → first STOP: median {1000 * statistics.median(taps):.0f} ms, "
          f"max {1000 * max(taps):.0f} ms over {len(taps)} keys (goal ≤ 800 ms: "
          f"{goals.check(max(taps) <= 0.8, 'tap ≤ 800 ms')})")
    ends = decode(frames[0][1], fmap) == STOP and decode(frames[-1][1], fmap) == STOP
    print(f"teleop: frames moving another index or with the wrong sign: {wrong} "
          f"({goals.check(wrong == 0, 'no wrong frame')}); first and last frame STOP: {ends} "
          f"({goals.check(ends, 'first and last frame STOP')})")


def _press(master: int, key: str) -> float:
    """Types ``key`` into the terminal; when."""
    at = time.monotonic()
    os.write(master, key.encode())
    return at


def _drain(fd: int) -> None:
    try:
        while os.read(fd, 4096):
            pass
    except OSError:
        pass


def check_without_listener(goals: Goals) -> None:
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
    met = seen is not None and seen <= 5.0 and proc.returncode != 0
    print(f"check: the failing link line after {seen} s (goal ≤ 5 s, exit non-zero: "
          f"{goals.check(met, 'check fails the link within 5 s')}), exit {proc.returncode}")


if __name__ == "__main__":
    goals = Goals("bench_bringup")
    teleop(goals)
    check_without_listener(goals)
    goals.exit()
