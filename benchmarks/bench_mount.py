"""Whole rendered missions with the simulated camera off its configured mounting.

The controller runs on the default config, told only the configured mounting; the world's
camera is off by a fixed pitch and height, either way (the realistic world otherwise, its
own drawn mounting error replaced by the fixed one). Prints successes per condition on the
same arenas, and their ratio to the camera where the config says.

    python benchmarks/bench_mount.py --seed 1200 --count 20
"""

from __future__ import annotations

import argparse
import math
import multiprocessing
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

CONDITIONS = {"as configured": (0.0, 0.0), "2.5° down, 1.5 cm high": (2.5, 0.015),
              "2.5° up, 1.5 cm low": (-2.5, -0.015)}


def run(job: tuple[str, int]) -> tuple[str, int, bool, float]:
    import dataclasses

    import corral.sim.faults
    from corral.sim.scenario import generate
    from corral.trees.run.simulate import simulate
    from corral.trees.settings import load_settings
    name, seed = job
    pitch_deg, height_m = CONDITIONS[name]
    original = corral.sim.faults.Faults.__init__

    def fixed(self, *args, **kwargs) -> None:  # noqa: ANN001
        original(self, *args, **kwargs)
        self.mount_error = (math.radians(pitch_deg), 0.0, height_m)
    corral.sim.faults.Faults.__init__ = fixed  # type: ignore[method-assign]
    settings = load_settings()
    settings = dataclasses.replace(settings, sim=dataclasses.replace(
        settings.sim, perception="render", world="realistic"))
    summary = simulate(settings, generate(seed)).summary
    return name, seed, bool(summary["success"]), float(summary["time_s"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--count", type=int, default=20)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    jobs = [(name, seed) for name in CONDITIONS
            for seed in range(args.seed, args.seed + args.count)]
    with multiprocessing.get_context("spawn").Pool(args.jobs) as pool:
        results = pool.map(run, jobs)
    base = sum(ok for name, _, ok, _ in results if name == "as configured")
    print(f"rendered missions, realistic world, arenas {args.seed}-{args.seed + args.count - 1}")
    for name in CONDITIONS:
        rows = [(ok, t) for n, _, ok, t in results if n == name]
        wins = sum(ok for ok, _ in rows)
        times = [t for ok, t in rows if ok]
        mean = sum(times) / len(times) if times else math.nan
        print(f"{name:>24}: {wins}/{len(rows)} succeed, mean time {mean:.1f} s, "
              f"{wins / max(1, base):.0%} of the camera as configured")


if __name__ == "__main__":
    main()
