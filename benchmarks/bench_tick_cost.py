"""The tick's cost: CPU seconds per simulated second, this version against an earlier one.

Every tick of a mission costs the same CPU on the robot's PC as in a bench, so the figure
that matters is CPU per simulated second, not missions per second (a faster mission is
shorter, and would hide a dearer tick). Both versions run the same tuning arenas in their
own bench (``missions``, in ``--jobs`` worker processes, model perception), each in a
process of its own; the CPU is the workers' (user + system, from ``getrusage``), the
simulated time the runs' own ``time_s``. The earlier version (default 9fabfd3, before the
post-mortems) had only the loopback TCP link: this version runs over it too, and over the
in-process link the benches use. The figures include the simulated world's own steps,
which both versions share. The machine's own speed drifts by a fifth from one minute to
the next, so the versions run in turn, ``--rounds`` times (the order swapped each round),
and the ratio is the rounds' median. Goal (#51): this version's CPU per simulated second
over TCP ≤ 1.0× the earlier one's; it exits 1 otherwise.

Run: python benchmarks/bench_tick_cost.py [--count 60] [--seed 500] [--world realistic]
     [--jobs 2] [--against REV] [--rounds 3]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench_throughput import BEFORE_POST_MORTEMS, old_tree  # noqa: E402
from goals import Goals, side_by_side_options  # noqa: E402

BENCH = """
import dataclasses, inspect, io, json, resource, sys
import corral.trees
assert corral.trees.__file__.startswith(sys.argv[1]), corral.trees.__file__
from corral.sim.scenario import generate
from corral.trees.settings import load_settings
from corral.trees.tools.bench import missions
world, seed, count, jobs, link = sys.argv[2], int(sys.argv[3]), int(sys.argv[4]), \\
    int(sys.argv[5]), sys.argv[6]
base = load_settings()
settings = dataclasses.replace(base, sim=dataclasses.replace(base.sim, world=world,
                                                             perception="model"))
work = [(settings, generate(seed + k), None) for k in range(count)]
kwargs = {"link": link} if "link" in inspect.signature(missions).parameters else {}
before = resource.getrusage(resource.RUSAGE_CHILDREN)
runs = missions(work, jobs, stream=io.StringIO(), **kwargs)
after = resource.getrusage(resource.RUSAGE_CHILDREN)
cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
print(json.dumps({"cpu_s": cpu, "sim_s": sum(r["time_s"] for r in runs),
                  "ticks": sum(r["ticks"] for r in runs),
                  "success": sum(r["success"] for r in runs)}))
"""


def this_tree(into: Path) -> Path:
    """A folder holding this work tree as the package ``corral`` (a link)."""
    os.symlink(ROOT, into / "corral")
    return into


def measure(site: Path, args: argparse.Namespace, link: str) -> dict[str, float]:
    """One version's bench of the arenas, in a process of its own."""
    env = {**os.environ, "PYTHONPATH": str(site)}
    out = subprocess.run([sys.executable, "-c", BENCH, str(site), args.world, str(args.seed),
                          str(args.count), str(args.jobs), link], capture_output=True,
                         text=True, env=env, check=True, cwd=site).stdout
    return json.loads(out.splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    side_by_side_options(ap, 60, BEFORE_POST_MORTEMS)
    ap.add_argument("--world", default="realistic")
    ap.add_argument("--rounds", type=int, default=3,
                    help="rounds of both versions, in turn (default 3): the ratio is their median")
    args = ap.parse_args()
    goals = Goals("bench_tick_cost")
    old_name = f"{args.against}, TCP"
    rounds: list[dict[str, dict[str, float]]] = []
    with tempfile.TemporaryDirectory() as now_dir, tempfile.TemporaryDirectory() as old_dir:
        now, old = this_tree(Path(now_dir)), old_tree(args.against, Path(old_dir))
        for k in range(args.rounds):  # in turn, the order swapped each round: the machine's
            # own drift (its clock, other work) falls on both versions alike
            order = [("this, TCP", now), (old_name, old)]
            got = {name: measure(site, args, "tcp") for name, site in
                   (order if k % 2 == 0 else order[::-1])}
            if k == 0:
                got["this, in-process"] = measure(now, args, "local")
            rounds.append(got)
    print(f"{args.count} {args.world} tuning arenas from {args.seed}, model perception, "
          f"{args.jobs} jobs, {args.rounds} rounds")
    print(f"{'round':>5} {'version':>20} {'CPU s':>8} {'sim s':>8} {'CPU / sim s':>12} "
          f"{'CPU / tick':>11} {'successes':>10}")
    ratios = []
    for k, figures in enumerate(rounds):
        for name, f in figures.items():
            print(f"{k + 1:>5} {name:>20} {f['cpu_s']:>8.1f} {f['sim_s']:>8.1f} "
                  f"{f['cpu_s'] / f['sim_s']:>12.4f} {1000 * f['cpu_s'] / f['ticks']:>9.2f}ms "
                  f"{int(f['success']):>10}")
        per = {name: f["cpu_s"] / f["sim_s"] for name, f in figures.items()}
        ratios.append(per["this, TCP"] / per[old_name])
    ratio = statistics.median(ratios)
    print(f"this ÷ {args.against}, CPU per simulated second over TCP, by round: "
          f"{', '.join(f'{r:.2f}' for r in ratios)}; median {ratio:.2f}×")
    print(f"goal: ≤ 1.0×: {goals.check(ratio <= 1.0, 'CPU per simulated second ≤ 1.0×')}")
    goals.exit()


if __name__ == "__main__":
    main()
