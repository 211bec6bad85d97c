"""Mission speed in the embedded world, on one core: simulated seconds per wall second.

- render: full 1280×720 RGB-D rendering, the real detector, the tree, TCP (goal ≥ 3×,
  stretch 5×);
- model: the geometric perception model, no images (goal ≥ 200×).
Also the cost of one tick of the tree (behaviours only, goal: median ≤ 300 µs) and frame to
command with detection (render mode, goal: p99 ≤ 20 ms).

Run: python benchmarks/bench_sim.py [--seeds 3]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from goals import Goals  # noqa: E402

from corral.sim.scenario import generate  # noqa: E402
from corral.trees.run.simulate import simulate  # noqa: E402
from corral.trees.settings import load_settings  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    args = ap.parse_args()
    os.sched_setaffinity(0, {0})
    cv2.setNumThreads(1)
    base = load_settings()
    print(f"{'mode':>7} {'missions':>8} {'sim s':>8} {'wall s':>8} {'ratio':>8}  goal")
    results = {}
    goals = Goals("bench_sim")
    for mode, least in (("render", 3.0), ("model", 200.0)):
        settings = dataclasses.replace(base, sim=dataclasses.replace(base.sim, perception=mode))
        runs = [simulate(settings, generate(seed)) for seed in range(1, args.seeds + 1)]
        sim_s = sum(r.summary["time_s"] for r in runs)
        wall = sum(r.timing.wall_s for r in runs)
        results[mode] = runs
        met = goals.check(sim_s / wall >= least, f"{mode} ≥ {least:g}×")
        print(f"{mode:>7} {len(runs):>8} {sim_s:>8.1f} {wall:>8.2f} {sim_s / wall:>7.1f}×  "
              f"≥ {least:g}×: {met}")
    render = results["render"]
    tree = np.concatenate([r.timing.tree for r in results["model"]]) * 1e6
    f2c = np.concatenate([r.timing.frame_to_command for r in render]) * 1e3
    rend = np.concatenate([r.timing.render for r in render]) * 1e3
    det = np.concatenate([r.timing.detect for r in render]) * 1e3
    print(f"tree tick (behaviours only):   median {np.median(tree):7.1f} µs   p99 "
          f"{np.percentile(tree, 99):7.1f} µs   goal: median ≤ 300 µs: "
          f"{goals.check(np.median(tree) <= 300, 'tree tick median ≤ 300 µs')}")
    print(f"frame to command (detection):  median {np.median(f2c):7.2f} ms   p99 "
          f"{np.percentile(f2c, 99):7.2f} ms   goal: p99 ≤ 20 ms: "
          f"{goals.check(np.percentile(f2c, 99) <= 20, 'frame to command p99 ≤ 20 ms')}")
    print(f"  of which: render median {np.median(rend):.2f} ms (not in frame to command), "
          f"detect median {np.median(det):.2f} ms")
    goals.exit()


if __name__ == "__main__":
    main()
