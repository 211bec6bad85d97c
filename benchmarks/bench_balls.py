"""Is the ball model honest? Whole missions on tuning arenas (model perception), and on every
tick, for each ball the model holds on the floor, whether the simulator's ball lay inside the
model's 2σ ellipse.

An honest Gaussian puts the truth inside its 2σ ellipse 86.5 % of the time; the goal is
85-99 % (issue #45): fewer, and the routes' and the pushes' σ are too thin; more, and the
model's σ is inflated. Printed: the share of ball-ticks (all runs pooled) with a 95 %
interval from resampling the runs, and the runs below 50 %.

Run: python benchmarks/bench_balls.py [--count 500] [--seed 10000] [--worlds varied]
"""

from __future__ import annotations

import argparse
import os
import random
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from goals import Goals  # noqa: E402

from corral.sim.scenario import generate, is_tuning_seed  # noqa: E402
from corral.trees.settings import load_settings  # noqa: E402
from corral.trees.tools.bench import run_bench  # noqa: E402


def coverage(runs: list[dict]) -> float:
    """The share of all ball-ticks inside the model's 2σ ellipse, pooled over ``runs``."""
    told = [r["balls"] for r in runs if r.get("balls")]
    ticks = sum(b["ticks"] for b in told)
    return sum(b["in_2sigma"] * b["ticks"] for b in told) / ticks if ticks else float("nan")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=500, help="arenas per world (default 500)")
    ap.add_argument("--seed", type=int, default=10000)
    ap.add_argument("--worlds", nargs="+", default=["varied"])
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    seeds = range(args.seed, args.seed + args.count)
    if not all(is_tuning_seed(s) for s in seeds):
        sys.exit(f"bench_balls: seeds {seeds.start}-{seeds.stop - 1} are not all tuning "
                 "arenas (0-999, 10000-19999)")
    goals = Goals("bench_balls")
    for world in args.worlds:
        settings = load_settings(extra={"sim": {"world": world, "perception": "model"}})
        runs = run_bench(settings, [generate(s) for s in seeds], ["optimal"], args.jobs,
                         None, stream=open(os.devnull, "w"))["optimal"]  # noqa: SIM115
        share = coverage(runs)
        rng = random.Random(0)
        resampled = sorted(coverage(rng.choices(runs, k=len(runs))) for _ in range(400))
        low, high = resampled[9], resampled[389]
        below = sum(1 for r in runs if r.get("balls") and r["balls"]["in_2sigma"] < 0.5)
        print(f"{len(runs)} {world} missions, seeds {seeds.start}-{seeds.stop - 1}, "
              "model perception")
        met = goals.check(0.85 <= share <= 0.99, f"{world} ball coverage 85-99 %")
        print(f"  true ball inside the model's 2σ ellipse: {100 * share:.1f} % of ball-ticks "
              f"[{100 * low:.1f}, {100 * high:.1f}] (goal 85-99 %: {met}; an honest "
              "Gaussian: 86.5 %)")
        print(f"  runs with under 50 % inside: {below} of {len(runs)}")
        print(f"  success {sum(r['success'] for r in runs)} of {len(runs)}", flush=True)
    goals.exit()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
