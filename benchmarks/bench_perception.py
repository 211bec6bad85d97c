"""Detector cost per 1280×720 RGB-D frame, on one core, against the straightforward pipeline.

Both run in the same loop on the same framesets from a RealSense recording (made here from
synthetic frames, depth from its own 1280×720 imager 15 mm to the left of colour):
- fast: colour blobs at half resolution, depth read only around each blob;
- straightforward: ``rs.align`` of the whole depth image to colour, then full-resolution
  segmentation.
Each includes turning the SDK's frameset into a Frame. Times are the CPU time of the
calling thread (``time.thread_time``), so the SDK's own playback threads, which read and
decode the file, are not counted against either. Goals: fast median ≤ 4 ms, ratio ≥ 5×,
largest position difference ≤ 1 cm.

Run: python benchmarks/bench_perception.py [--frames 40] [--passes 3]
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from goals import Goals  # noqa: E402

from corral.perception.detector import Detector  # noqa: E402
from corral.perception.frame import Frame, Intrinsics, Mounting  # noqa: E402
from corral.perception.geometry import to_frame  # noqa: E402
from corral.perception.realsense import Recording, import_rs  # noqa: E402
from corral.perception.recording import StreamSpec, write_bag  # noqa: E402
from corral.sim.render import Renderer, SceneBall  # noqa: E402
from corral.trees.settings import load_settings  # noqa: E402
from tests import synthetic  # noqa: E402

DEPTH = Intrinsics(1280, 720, 645.0, 645.0, 640.0, 360.0)


def scenes(n: int, rng: np.random.Generator) -> list[tuple[tuple[float, float, float],
                                                           list[SceneBall]]]:
    out = []
    for _ in range(n):
        balls = [SceneBall(float(rng.uniform(1.0, 4.5)), float(rng.uniform(-1.2, 1.2)), c)
                 for c in ("blue", "blue", "blue", "red", "red", "red")]
        out.append(((0.45, float(rng.uniform(-0.3, 0.3)), float(rng.uniform(-0.4, 0.4))), balls))
    return out


def truth(pose: tuple[float, float, float], balls: list[SceneBall]
          ) -> list[tuple[str, tuple[float, float]]]:
    return [(b.color, to_frame((b.x, b.y), pose[:2], pose[2])) for b in balls]


def make_recording(path: Path, n: int) -> list:
    s = load_settings()
    cam = s.camera
    m = cam.mounting
    color_r = Renderer(cam.intrinsics, m, (5.0, 3.0), 0.25, 0.036, 0.001, synthetic.NOISE, 1)
    depth_r = Renderer(DEPTH, Mounting(m.forward_m, m.left_m + 0.015, m.height_m, m.pitch_rad),
                       (5.0, 3.0), 0.25, 0.036, 0.001, synthetic.NOISE, 2)
    rng = np.random.default_rng(5)
    layout = scenes(n, rng)

    def frames():
        for pose, balls in layout:
            bgr, _ = color_r.render(pose, balls, rng)
            _, depth = depth_r.render(pose, balls, rng)
            yield bgr, depth
    write_bag(path, frames(), StreamSpec(cam.intrinsics, DEPTH, "bgr8", 0.001, 30,
                                         (-0.015, 0.0, 0.0)))
    return [truth(pose, balls) for pose, balls in layout]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=40)
    ap.add_argument("--passes", type=int, default=3)
    args = ap.parse_args()
    os.sched_setaffinity(0, {0})
    cv2.setNumThreads(1)
    s = load_settings()
    fast = Detector(s.detector, s.camera)
    full = Detector(synthetic.with_detector(s, downscale=1).detector, s.camera)
    rs = import_rs()
    align = rs.align(rs.stream.color)
    t_fast, t_full, frames_seen = [], [], 0
    diffs: list[tuple[float, float]] = []  # (range from the robot, fast vs straightforward)
    errors: dict[str, list[float]] = {"fast": [], "straightforward": []}  # against the truth
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "bench.bag"
        truths = make_recording(path, args.frames)
        for _ in range(args.passes):
            rec = Recording(path)
            p = rec._p
            rec._playback.resume()  # the recording is opened paused; its reader resumes it
            while True:
                ok, fs = p.pipe.try_wait_for_frames(2000)
                if not ok:
                    break
                t0 = time.thread_time()
                frame = p.to_frame(fs)
                if frame is None:
                    continue
                a = fast.detect(frame)
                t1 = time.thread_time()
                depth = align.process(fs).get_depth_frame()
                aligned = Frame(np.asanyarray(fs.get_color_frame().get_data()).copy(),
                                np.asanyarray(depth.get_data()).copy(), p.color_intr,
                                p.depth_scale, frame.stamp, frame.number)
                b = full.detect(aligned)
                t2 = time.thread_time()
                t_fast.append((t1 - t0) * 1e3)
                t_full.append((t2 - t1) * 1e3)
                frames_seen += 1
                if a.counts() != b.counts():
                    diffs.append((0.0, math.inf))
                    continue
                for color in ("blue", "red", "green"):
                    for x, y in zip(getattr(a, color), getattr(b, color), strict=True):
                        diffs.append((math.hypot(*y.xy), math.dist(x.xy, y.xy)))
                for name, obs in (("fast", a), ("straightforward", b)):
                    for color in ("blue", "red", "green"):
                        for ball in getattr(obs, color):
                            errors[name].append(min(math.dist(ball.xy, xy) for c, xy in
                                                    truths[frame.number] if c == color))
            rec.close()
    goals = Goals("bench_perception")
    mf, mr = statistics.median(t_fast), statistics.median(t_full)
    print(f"frames: {frames_seen} (1280×720 colour, 1280×720 depth from its own imager), "
          "CPU time of one thread")
    print(f"fast (half-res blobs, depth at blobs):     median {mf:6.2f} ms   "
          f"p90 {np.percentile(t_fast, 90):6.2f} ms   goal ≤ 4 ms: "
          f"{goals.check(mf <= 4.0, 'fast ≤ 4 ms')}")
    print(f"straightforward (rs.align + full res):     median {mr:6.2f} ms   "
          f"p90 {np.percentile(t_full, 90):6.2f} ms")
    print(f"ratio straightforward / fast:              {mr / mf:6.2f}×       goal ≥ 5×: "
          f"{goals.check(mr / mf >= 5.0, 'fast ≥ 5× straightforward')}")
    worst = max(d for _, d in diffs)
    near = max((d for r, d in diffs if r <= 2.5), default=0.0)
    print(f"largest position difference, all balls:    {worst * 100:6.2f} cm      goal ≤ 1 cm: "
          f"{goals.check(worst <= 0.01, 'fast and straightforward within 1 cm')}")
    print(f"largest position difference, up to 2.5 m:  {near * 100:6.2f} cm")
    for name, errs in errors.items():
        med = statistics.median(errs) * 100
        print(f"error against the true pose, {name:>15}: median {med:5.2f} cm, "
              f"max {max(errs) * 100:5.2f} cm")
    goals.exit()


if __name__ == "__main__":
    main()
