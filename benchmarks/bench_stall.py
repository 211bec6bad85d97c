"""Camera stalls and link drops on the robot side, in real time, through ``corral run``'s
own loop (trees.run.robot.RobotLoop) with a recording as the camera (perception.realsense
.Replay, as ``corral run --camera FILE --loop``) and the myRIO side a real TCP listener that
timestamps every frame it receives.

- Stalls: the recording's frames pass through a source that stops at random moments for
  0.3-0.6 s (the frames of that time are lost, as from a stalled camera). For each stall
  that began while the robot was commanding motion: the time from the first frame that did
  not come to the first STOP frame on the wire (goal: p99 ≤ 150 ms over ≥ 50 stalls), and
  the STOP frames a second on the wire while it lasts (goal ≥ 20).
- Link: the listener goes away for 1-2 s and comes back on the same port; the time from
  its return to the first motion frame on the wire (goal ≤ 1 s).

Run: python benchmarks/bench_stall.py [--stalls 80] [--drops 8]
"""

from __future__ import annotations

import argparse
import dataclasses
import random
import socket
import statistics
import struct
import sys
import tempfile
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from goals import Goals  # noqa: E402

from corral.perception.feed import FrameFeed  # noqa: E402
from corral.perception.frame import Intrinsics  # noqa: E402
from corral.perception.realsense import Replay  # noqa: E402
from corral.perception.recording import StreamSpec, write_db3  # noqa: E402
from corral.transport.client import MyRioClient  # noqa: E402
from corral.transport.codec import FRAME_BYTES  # noqa: E402
from corral.trees.run.robot import RobotLoop  # noqa: E402
from corral.trees.settings import load_settings  # noqa: E402
from tests import synthetic  # noqa: E402

clock = time.monotonic


class Listener:
    """The myRIO side: accepts, reads whole frames, timestamps each (clock, is STOP)."""

    def __init__(self) -> None:
        self.frames: list[tuple[float, bool]] = []
        self.server = socket.create_server(("127.0.0.1", 0))
        self.port = self.server.getsockname()[1]
        self.up_since = clock()
        self._stop = threading.Event()
        threading.Thread(target=self._serve, args=(self.server,), daemon=True).start()

    def _serve(self, server: socket.socket) -> None:
        while not self._stop.is_set():
            try:
                conn, _ = server.accept()
            except OSError:
                return
            with conn:
                buf = b""
                while True:
                    try:
                        chunk = conn.recv(4096)
                    except OSError:
                        break
                    if not chunk:
                        break
                    buf += chunk
                    while len(buf) >= FRAME_BYTES:
                        frame, buf = buf[:FRAME_BYTES], buf[FRAME_BYTES:]
                        values = struct.unpack("<24f", frame)
                        self.frames.append((clock(), not any(values)))
                    if self.server is not server:
                        break

    def drop(self) -> None:
        """The peer goes away: its listening socket and connection close."""
        old, self.server = self.server, None
        old.close()

    def back(self) -> None:
        self.server = socket.create_server(("127.0.0.1", self.port))
        self.up_since = clock()
        threading.Thread(target=self._serve, args=(self.server,), daemon=True).start()


class Stalling:
    """Frames from ``frames``, with random stalls; records when each stall began."""

    def __init__(self, frames, rng: random.Random, every_s: tuple[float, float],
                 length_s: tuple[float, float]) -> None:
        self.frames, self.rng, self.every, self.length = frames, rng, every_s, length_s
        self.stalls: list[tuple[float, float]] = []
        self.enabled = True

    def __iter__(self):
        next_stall = clock() + 3.0 + self.rng.uniform(*self.every)  # survey first
        until = 0.0
        for frame in self.frames:
            now = clock()
            if now < until:
                continue  # lost, as a stalled camera loses it
            if self.enabled and now >= next_stall:
                until = now + self.rng.uniform(*self.length)
                self.stalls.append((now, until))
                next_stall = until + self.rng.uniform(*self.every)
                continue
            yield frame


def p(values: list[float], q: float) -> float:
    s = sorted(values)
    return s[min(len(s) - 1, int(round(q * (len(s) - 1))))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stalls", type=int, default=80)
    parser.add_argument("--drops", type=int, default=8)
    args = parser.parse_args()
    settings = load_settings()
    tmp = Path(tempfile.mkdtemp(prefix="corral-stall-"))
    rec = tmp / "start.db3"
    cam = Intrinsics(640, 480, 615.0, 615.0, 320.0, 240.0)
    color_r, _ = synthetic.renderers(dataclasses.replace(settings, camera=dataclasses.replace(
        settings.camera, width=640, height=480, fx=615.0, fy=615.0, cx=320.0, cy=240.0)))
    import numpy as np
    rng_np = np.random.default_rng(0)
    scene = synthetic.SCENES[1]
    frames = [color_r.render(scene.pose, scene.balls, rng_np) for _ in range(4)]
    write_db3(rec, (frames[i % 4] for i in range(45)),
              StreamSpec(cam, cam, "bgr8", settings.camera.depth_scale_m, 30))

    listener = Listener()
    link = dataclasses.replace(settings.myrio, host="127.0.0.1", port=listener.port)
    client = MyRioClient(link).start()
    client.wait_connected(5)
    replay = Replay(rec, loop=True)
    stalling = Stalling(replay.frames(), random.Random(7), (0.5, 0.9), (0.3, 0.6))
    feed = FrameFeed(iter(stalling), clock).start()
    loop = RobotLoop(settings, feed, client)
    runner = threading.Thread(target=lambda: loop.run(), daemon=True)
    runner.start()
    while len(stalling.stalls) < args.stalls + 1:
        time.sleep(0.2)
    stalling.enabled = False
    time.sleep(1.0)
    # link drops: the peer goes away and comes back
    returns = []
    for k in range(args.drops):
        listener.drop()
        time.sleep(1.0 + 0.1 * k)
        listener.back()
        t_back = listener.up_since
        while not any(t >= t_back and not is_stop for t, is_stop in listener.frames[-200:]):
            time.sleep(0.01)
            if clock() - t_back > 10:
                break
        first = next((t for t, is_stop in listener.frames if t >= t_back and not is_stop),
                     None)
        returns.append((first - t_back) if first is not None else float("inf"))
        time.sleep(0.5)
    wire = list(listener.frames)
    loop.request_stop()
    runner.join(5)
    feed.close()
    client.close()
    replay.close()

    latencies, rates = [], []
    for start, end in stalling.stalls[:-1]:
        before = [is_stop for t, is_stop in wire if t < start]
        if not before or before[-1]:
            continue  # already stopped when the stall began (survey, a loop restart)
        first = next((t for t, is_stop in wire if t >= start and is_stop), None)
        if first is None or first > end + 1.0:
            latencies.append(float("inf"))
            continue
        latencies.append(first - start)
        stops = [t for t, is_stop in wire if first <= t < end and is_stop]
        if end - first > 0.1:
            rates.append(len(stops) / (end - first))
    goals = Goals("bench_stall")
    ms = [1000 * x for x in latencies]
    goals.check(len(ms) >= 50, "≥ 50 stalls measured")
    print(f"stalls measured (robot moving when the camera stopped): {len(ms)} of "
          f"{len(stalling.stalls) - 1}")
    print(f"camera stall → first STOP on the wire: median {statistics.median(ms):.0f} ms, "
          f"p99 {p(ms, 0.99):.0f} ms, max {max(ms):.0f} ms (goal p99 ≤ 150 ms: "
          f"{goals.check(p(ms, 0.99) <= 150, 'stall to STOP p99 ≤ 150 ms')})")
    print(f"STOP frames a second during a stall: min {min(rates):.1f}, median "
          f"{statistics.median(rates):.1f} (goal, the median, ≥ 20: "
          f"{goals.check(statistics.median(rates) >= 20, 'STOP ≥ 20 a second')})")
    print(f"link back → first motion frame: median {1000 * statistics.median(returns):.0f} ms, "
          f"max {1000 * max(returns):.0f} ms over {len(returns)} returns (goal ≤ 1000 ms: "
          f"{goals.check(max(returns) <= 1.0, 'link back to motion ≤ 1 s')})")
    print(f"tick rate {settings.run.tick_hz:g} Hz, observation age limit "
          f"{1000 * settings.behaviours.safety.max_observation_age_s:.0f} ms")
    goals.exit()


if __name__ == "__main__":
    main()
