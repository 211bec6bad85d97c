"""Bench throughput on 2 cores: missions per second over the in-process link and over TCP.

``corral bench`` runs its missions over an in-process myRIO link (transport/local.py): the
same 96-byte frames with no socket round trip each tick. This runs the same arenas in each
world both ways, in ``--jobs`` worker processes, prints missions/s for each path and their
ratio (the two measured side by side, the paths alternating world by world), and checks that
every run came out the same to the bit both ways. Goal: ≥ 4 missions/s in model perception,
identical on 50 arenas per world.

Run: python benchmarks/bench_throughput.py [--count 50] [--seed 10000] [--jobs 2]
"""

from __future__ import annotations

import argparse
import dataclasses
import io
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from corral.sim.scenario import generate  # noqa: E402
from corral.trees.settings import load_settings  # noqa: E402
from corral.trees.tools.bench import missions  # noqa: E402

WORLDS = ("ideal", "realistic", "harsh", "varied")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=50, help="arenas per world (default 50)")
    ap.add_argument("--seed", type=int, default=10000, help="first tuning arena")
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    base = load_settings()
    arenas = [generate(args.seed + k) for k in range(args.count)]
    wall = {"local": 0.0, "tcp": 0.0}
    runs = 0
    print(f"{'world':>10} {'local /s':>9} {'tcp /s':>9} {'ratio':>6}  identical")
    for k, world in enumerate(WORLDS):
        settings = dataclasses.replace(base, sim=dataclasses.replace(
            base.sim, world=world, perception="model"))
        work = [(settings, a, None) for a in arenas]
        got, took = {}, {}
        for link in (("local", "tcp") if k % 2 == 0 else ("tcp", "local")):
            started = time.perf_counter()
            got[link] = missions(work, args.jobs, stream=io.StringIO(), link=link)
            took[link] = time.perf_counter() - started
            wall[link] += took[link]
        same = sum(a == b for a, b in zip(got["local"], got["tcp"], strict=True))
        runs += len(arenas)
        print(f"{world:>10} {len(arenas) / took['local']:>9.2f} {len(arenas) / took['tcp']:>9.2f}"
              f" {took['tcp'] / took['local']:>5.2f}×  {same} of {len(arenas)}")
    local, tcp = runs / wall["local"], runs / wall["tcp"]
    print(f"{'all':>10} {local:>9.2f} {tcp:>9.2f} {wall['tcp'] / wall['local']:>5.2f}×  "
          f"(model perception, {args.jobs} jobs; goal ≥ 4 missions/s over the local link)")


if __name__ == "__main__":
    main()
