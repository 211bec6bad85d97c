"""Is the ball model honest? Whole missions on tuning arenas (model perception), and on every
tick, the simulator's balls on the floor paired with the model's, whether each true ball lay
inside its model ball's 2σ ellipse; a ball the model lost or believes taken in, and a model
ball with no true one, count outside (``postmortem.ball_honesty``).

An honest Gaussian puts the truth inside its 2σ ellipse 86.5 % of the time; the goal is
80-92 % in every world (issue #51): fewer, and the routes' and the pushes' σ are too thin;
more, and the model's σ is inflated. Printed: the share of ball-ticks (all runs pooled)
with a 95 % interval from resampling the runs, and the runs below 50 %.

Run: python benchmarks/bench_balls.py [--count 500] [--seed 10000]
     [--worlds realistic harsh varied]
"""

from __future__ import annotations

import random
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from goals import Goals, tuning_missions  # noqa: E402


def coverage(runs: list[dict]) -> float:
    """The share of all ball-ticks inside the model's 2σ ellipse, pooled over ``runs``."""
    told = [r["balls"] for r in runs if r.get("balls")]
    ticks = sum(b["ticks"] for b in told)
    return sum(b["in_2sigma"] * b["ticks"] for b in told) / ticks if ticks else float("nan")


def main() -> int:
    goals = Goals("bench_balls")
    for world, seeds, runs in tuning_missions("bench_balls", __doc__,
                                              ["realistic", "harsh", "varied"]):
        share = coverage(runs)
        rng = random.Random(0)
        resampled = sorted(coverage(rng.choices(runs, k=len(runs))) for _ in range(400))
        low, high = resampled[9], resampled[389]
        below = sum(1 for r in runs if r.get("balls") and r["balls"]["in_2sigma"] < 0.5)
        print(f"{len(runs)} {world} missions, seeds {seeds.start}-{seeds.stop - 1}, "
              "model perception")
        met = goals.check(0.80 <= share <= 0.92, f"{world} ball coverage 80-92 %")
        print(f"  true ball inside the model's 2σ ellipse: {100 * share:.1f} % of ball-ticks "
              f"[{100 * low:.1f}, {100 * high:.1f}] (goal 80-92 %: {met}; an honest "
              "Gaussian: 86.5 %)")
        print(f"  runs with under 50 % inside: {below} of {len(runs)}")
        print(f"  success {sum(r['success'] for r in runs)} of {len(runs)}", flush=True)
    goals.exit()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
