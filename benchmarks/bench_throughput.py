"""Bench throughput on 2 cores: missions per second, against the version before the post-mortems.

``corral bench`` runs its missions over an in-process myRIO link (transport/local.py): the
same 96-byte frames with no socket round trip each tick. This runs the same arenas in each
world three ways, in ``--jobs`` worker processes, side by side (the order turning world by
world): this version over the in-process link, this version over TCP, and the version
``--against`` (default: the one before the post-mortems, which had only TCP) as its own
bench ran them. It prints missions/s for each and their ratios, and checks that every run
came out the same to the bit over both links. Goals: this bench no slower than the version
before the post-mortems (≥ 1.0×), and identical runs over both links; it exits 1 otherwise.

Run: python benchmarks/bench_throughput.py [--count 50] [--seed 500] [--jobs 2] [--against REV]
"""

from __future__ import annotations

import argparse
import dataclasses
import io
import json
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from goals import Goals, side_by_side_options  # noqa: E402

from corral.sim.scenario import generate  # noqa: E402
from corral.trees.settings import load_settings  # noqa: E402
from corral.trees.tools.bench import missions  # noqa: E402

WORLDS = ("ideal", "realistic", "harsh", "varied")
BEFORE_POST_MORTEMS = "9fabfd3"  # the last commit before f34dcb7 (#39, the post-mortems)

OLD_BENCH = """
import io, json, sys, time, dataclasses
import corral.trees
assert corral.trees.__file__.startswith(sys.argv[1]), corral.trees.__file__
from corral.sim.scenario import generate
from corral.trees.settings import load_settings
from corral.trees.tools.bench import missions
world, seed, count, jobs = sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
base = load_settings()
settings = dataclasses.replace(base, sim=dataclasses.replace(base.sim, world=world,
                                                             perception="model"))
work = [(settings, generate(seed + k), None) for k in range(count)]
started = time.perf_counter()
runs = missions(work, jobs, stream=io.StringIO())
print(json.dumps({"took": time.perf_counter() - started,
                  "success": sum(r["success"] for r in runs)}))
"""


def old_tree(rev: str, into: Path) -> Path:
    """The version ``rev`` as a package ``corral`` under ``into`` (git archive, no checkout)."""
    tar = into / "old.tar"
    subprocess.run(["git", "-C", str(ROOT), "archive", "-o", str(tar), rev], check=True)
    with tarfile.open(tar) as t:
        t.extractall(into / "corral", filter="data")
    return into


def old_rate(site: Path, world: str, seed: int, count: int, jobs: int) -> float:
    """Seconds the old version's bench takes for the arenas, timed inside its own process."""
    env = {**os.environ, "PYTHONPATH": str(site)}
    out = subprocess.run([sys.executable, "-c", OLD_BENCH, str(site), world, str(seed),
                          str(count), str(jobs)], capture_output=True, text=True, env=env,
                         check=True, cwd=site).stdout
    return float(json.loads(out.splitlines()[-1])["took"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    side_by_side_options(ap, 50, BEFORE_POST_MORTEMS)
    args = ap.parse_args()
    goals = Goals("bench_throughput")
    base = load_settings()
    arenas = [generate(args.seed + k) for k in range(args.count)]
    wall = {"local": 0.0, "tcp": 0.0, "before": 0.0}
    runs = 0
    with tempfile.TemporaryDirectory() as tmp:
        site = old_tree(args.against, Path(tmp))
        print(f"{'world':>10} {'local /s':>9} {'tcp /s':>9} {'before /s':>10} "
              f"{'local ÷ before':>15}  identical")
        for k, world in enumerate(WORLDS):
            settings = dataclasses.replace(base, sim=dataclasses.replace(
                base.sim, world=world, perception="model"))
            work = [(settings, a, None) for a in arenas]
            got, took = {}, {}
            order = ("local", "tcp", "before")
            for way in order[k % 3:] + order[:k % 3]:
                if way == "before":
                    took[way] = old_rate(site, world, args.seed, args.count, args.jobs)
                else:
                    started = time.perf_counter()
                    got[way] = missions(work, args.jobs, stream=io.StringIO(), link=way)
                    took[way] = time.perf_counter() - started
                wall[way] += took[way]
            same = sum(a == b for a, b in zip(got["local"], got["tcp"], strict=True))
            goals.check(same == len(arenas), f"{world}: identical over both links")
            runs += len(arenas)
            rate = {w: len(arenas) / t for w, t in took.items()}
            print(f"{world:>10} {rate['local']:>9.2f} {rate['tcp']:>9.2f} {rate['before']:>10.2f}"
                  f" {rate['local'] / rate['before']:>14.2f}×  {same} of {len(arenas)}",
                  flush=True)
    rate = {w: runs / t for w, t in wall.items()}
    ratio = rate["local"] / rate["before"]
    print(f"{'all':>10} {rate['local']:>9.2f} {rate['tcp']:>9.2f} {rate['before']:>10.2f} "
          f"{ratio:>14.2f}×  (model perception, {args.jobs} jobs, against {args.against})")
    print(f"goal: this bench ≥ 1.0× the version before the post-mortems: "
          f"{goals.check(ratio >= 1.0, 'throughput ≥ 1.0× before the post-mortems')}")
    goals.exit()


if __name__ == "__main__":
    main()
