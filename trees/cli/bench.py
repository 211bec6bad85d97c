"""``corral bench``: many simulated missions and their statistics (trees/tools/bench.py)."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from corral.trees.cli.options import WORLD_HELP, add_config, add_ray, settings_from, with_overrides
from corral.trees.settings import SettingsError


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``corral bench``'s options."""
    p = sub.add_parser("bench", help="many missions: success rate and times, with pictures",
                       description="Runs many simulated missions in parallel and prints a "
                                   "table: success rate with its 95 % interval, mean/median/"
                                   "p90 time, red touches, wall hits, failure reasons, and "
                                   "the mean of time ÷ the honest bound (sim/oracle.py: a time "
                                   "no run can beat) and, with --planner both, the planner's "
                                   "gain against the bound's own best ÷ nearest-first.")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--count", type=int, default=20, help="random arenas (default 20)")
    where.add_argument("--scenarios", metavar="DIR", help="every *.yaml scenario in DIR")
    p.add_argument("--seed", type=int, default=0,
                   help="first arena seed (default 0: tuning arenas are seeds below 1000; "
                        "reported figures name an unspent evaluation block, e.g. 4000)")
    p.add_argument("--planner", choices=("optimal", "greedy", "both"), default="optimal")
    p.add_argument("--perception", choices=("render", "model"), default="model",
                   help="default model: the fast geometric perception")
    p.add_argument("--world", metavar="WORLD",
                   help=WORLD_HELP + " (default sim.world: realistic)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                   help="worker processes (default: one per core)")
    p.add_argument("--out", metavar="DIR",
                   help="write runs.json, histogram.png, worst.png and each run's files")
    p.add_argument("--json", action="store_true", help="print the statistics as JSON")
    add_ray(p)
    add_config(p)
    p.set_defaults(func=handle)


def handle(args: argparse.Namespace) -> int:
    """Runs the missions in parallel and prints their table (or JSON); --out writes the pictures."""
    import json

    from corral.trees.tools.bench import run_bench, scenarios_from, stats, table, write_outputs

    settings = with_overrides(settings_from(args), args)
    if args.count < 1 or args.jobs < 1:
        raise SettingsError("bench: --count and --jobs take a whole number of at least 1")
    scenarios = scenarios_from(args.count, args.seed, args.scenarios)
    planners = ["optimal", "greedy"] if args.planner == "both" else [args.planner]
    out = Path(args.out) if args.out else None
    runs_by_planner = run_bench(settings, scenarios, planners, args.jobs, out, ray=args.ray)
    if out is not None:
        write_outputs(runs_by_planner, out)
    if args.json:
        print(json.dumps({p: stats(runs) for p, runs in runs_by_planner.items()}))
    else:
        print(f"{len(scenarios)} arenas, {settings.sim.perception} perception, "
              f"{settings.sim.world} world")
        print(table(runs_by_planner), end="")
        if out is not None:
            print(f"runs: {out / 'runs.json'}  histogram: {out / 'histogram.png'}  "
                  f"stages: {out / 'stages.png'}  worst runs: {out / 'worst.png'}")
    return 0
