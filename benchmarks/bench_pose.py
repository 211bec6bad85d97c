"""Is the pose honest? Whole missions on tuning arenas (model perception), and on every tick
whether the simulator's true position lay inside the pose filter's 2σ ellipse.

An honest Gaussian puts the truth inside its 2σ ellipse on 86.5 % of ticks; the goal is
85-99 %: fewer, and the margins drawn from σ are too thin; more, and σ is inflated (the
margins shut ways that are open). Printed: the share of ticks (all runs pooled, so a long
run counts for its length) with a 95 % interval from resampling the runs, the share of runs
below 50 %, and the median σ and error.

Run: python benchmarks/bench_pose.py [--count 500] [--seed 10000] [--worlds realistic harsh varied]
"""

from __future__ import annotations

import random
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from goals import Goals, tuning_missions  # noqa: E402

from corral.trees.tools.bench_stats import pose_coverage  # noqa: E402


def main() -> int:
    goals = Goals("bench_pose")
    for world, seeds, runs in tuning_missions("bench_pose", __doc__,
                                              ["realistic", "harsh", "varied"]):
        share = pose_coverage(runs)
        rng = random.Random(0)
        resampled = sorted(pose_coverage(rng.choices(runs, k=len(runs))) for _ in range(400))
        low, high = resampled[9], resampled[389]
        told = [r["pose"] for r in runs if r.get("pose")]
        below = sum(1 for p in told if p["in_2sigma"] < 0.5)
        print(f"{len(runs)} {world} missions, seeds {seeds.start}-{seeds.stop - 1}, "
              "model perception")
        met = goals.check(0.85 <= share <= 0.99, f"{world} coverage 85-99 %")
        print(f"  true position inside the 2σ ellipse: {100 * share:.1f} % of ticks "
              f"[{100 * low:.1f}, {100 * high:.1f}] (goal 85-99 %: {met}; an honest "
              "Gaussian: 86.5 %)")
        print(f"  runs with under 50 % of their ticks inside: {below} of {len(told)}")
        print(f"  median σ (major axis) "
              f"{statistics.median(p['sigma_m_median'] for p in told):.3f} m, median error "
              f"{statistics.median(p['error_m_median'] for p in told):.3f} m")
        print(f"  success {sum(r['success'] for r in runs)} of {len(runs)}", flush=True)
    goals.exit()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
