"""Planning time for N = 3, 8 and 12 blue balls (goal: under 50 ms at N = 12).

Run: python benchmarks/bench_planner.py
"""

from __future__ import annotations

import dataclasses
import math
import random
import statistics
import time

from goals import Goals  # noqa: E402

from corral.behaviours.algorithms.order import make_plan
from corral.perception.observation import Ball, Observation
from corral.trees.settings import load_settings


def layout(n: int, rng: random.Random) -> Observation:
    def ball() -> Ball:
        x, y = rng.uniform(0.5, 4.5), rng.uniform(-1.5, 1.5)
        return Ball(x, y, math.hypot(x, y), 10.0)
    return Observation(stamp=0.0, blue=tuple(ball() for _ in range(n)),
                       red=tuple(ball() for _ in range(3)))


def main() -> None:
    goals = Goals("bench_planner")
    base = load_settings().planner
    rng = random.Random(12)
    print(f"{'N':>3} {'search':>12} {'median ms':>10} {'max ms':>8}")
    for n in (3, 8, 12):
        s = dataclasses.replace(base, expected_blue=n)
        times = []
        for _ in range(15):
            obs = layout(n, rng)
            t0 = time.perf_counter()
            make_plan(obs, s)
            times.append((time.perf_counter() - t0) * 1e3)
        search = "brute force" if n <= s.brute_force_max else "DP"
        print(f"{n:>3} {search:>12} {statistics.median(times):>10.2f} {max(times):>8.2f}")
    print(f"goal: N = 12 under 50 ms: {goals.check(max(times) < 50.0, 'N = 12 under 50 ms')}")
    goals.exit()


if __name__ == "__main__":
    main()
