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

import argparse
import os
import random
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from goals import Goals  # noqa: E402

from corral.sim.scenario import generate, is_tuning_seed  # noqa: E402
from corral.trees.settings import load_settings  # noqa: E402
from corral.trees.tools.bench import pose_coverage, run_bench  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=500, help="arenas per world (default 500)")
    ap.add_argument("--seed", type=int, default=10000)
    ap.add_argument("--worlds", nargs="+", default=["realistic", "harsh", "varied"])
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    seeds = range(args.seed, args.seed + args.count)
    if not all(is_tuning_seed(s) for s in seeds):
        sys.exit(f"bench_pose: seeds {seeds.start}-{seeds.stop - 1} are not all tuning arenas "
                 "(0-999, 10000-19999)")
    goals = Goals("bench_pose")
    for world in args.worlds:
        settings = load_settings(extra={"sim": {"world": world, "perception": "model"}})
        runs = run_bench(settings, [generate(s) for s in seeds], ["optimal"], args.jobs,
                         None, stream=open(os.devnull, "w"))["optimal"]  # noqa: SIM115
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
