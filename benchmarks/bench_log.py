"""What run.mcap costs: corral sim's wall time in render mode with and without it (every
frame logged, the default), and the file's size per simulated minute.

Goals: logging costs ≤ 10 % of the wall time; a 120 s mission's log (run.mcap, which holds
every tick's record and the images at their default rate; ticks.jsonl beside it) ≤ 20 MB.
The machine is shared by the sim's own threads (the myRIO endpoint, the JPEG worker), so
it runs unpinned, as `corral sim` does.

Run: python benchmarks/bench_log.py [--seeds 3]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from goals import Goals  # noqa: E402

from corral.sim.scenario import generate  # noqa: E402
from corral.trees.run.simulate import simulate  # noqa: E402
from corral.trees.settings import load_settings  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    args = ap.parse_args()
    goals = Goals("bench_log")
    base = load_settings()
    base = dataclasses.replace(base, sim=dataclasses.replace(base.sim, perception="render"))
    off = dataclasses.replace(base, log=dataclasses.replace(base.log, mcap=False))
    walls = {"without": 0.0, "with": 0.0}
    sim_s, size, jsonl = 0.0, 0, 0
    for seed in range(1, args.seeds + 1):
        for name, settings in (("without", off), ("with", base)):
            with tempfile.TemporaryDirectory() as out:
                r = simulate(settings, generate(seed), Path(out))
                walls[name] += r.timing.wall_s
                if name == "with":
                    sim_s += r.summary["time_s"]
                    size += (Path(out) / "run.mcap").stat().st_size
                    jsonl += (Path(out) / "ticks.jsonl").stat().st_size
    cost = walls["with"] / walls["without"] - 1
    per_minute = size / 1e6 * 60 / sim_s
    print(f"{args.seeds} rendered missions, {sim_s:.1f} simulated s")
    print(f"wall time without run.mcap {walls['without']:.2f} s, with {walls['with']:.2f} s: "
          f"logging costs {100 * cost:+.1f} %  (goal ≤ 10 %: "
          f"{goals.check(cost <= 0.10, 'logging ≤ 10 %')})")
    print(f"run.mcap {size / 1e6:.1f} MB in all: {per_minute:.1f} MB per simulated minute, "
          f"{2 * per_minute:.1f} MB for a 120 s mission (goal ≤ 20 MB: "
          f"{goals.check(2 * per_minute <= 20, 'run.mcap ≤ 20 MB for 120 s')}); ticks.jsonl "
          f"{2 * jsonl / 1e6 * 60 / sim_s:.1f} MB for 120 s")
    goals.exit()


if __name__ == "__main__":
    main()
