"""``corral bench``: many simulated missions and their statistics (trees/tools/bench.py).

``--failures DIR`` makes each failed run a folder that reproduces it
(trees/tools/failures.py); ``--compare RUNS.json`` runs the arenas of an earlier bench again
and pairs the runs (trees/tools/compare.py).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from corral.trees.cli.options import WORLD_HELP, add_config, add_ray, settings_from, with_overrides
from corral.trees.settings import SettingsError

if TYPE_CHECKING:
    from corral.behaviours.algorithms.order import PlannerMode

DEFAULTS = {"count": 20, "seed": 0, "planner": "optimal", "perception": "model"}
FROM_RUNS = ("count", "scenarios", "seed", "planner", "perception", "world")  # --compare's


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``corral bench``'s options."""
    p = sub.add_parser("bench", help="many missions: success rate and times, with pictures",
                       description="Runs many simulated missions in parallel and prints a "
                                   "table: success rate with its 95 % interval, mean/median/"
                                   "p90 time, red touches, wall hits, why each failed run "
                                   "failed (a post-mortem class, with the arenas), and the "
                                   "mean of time ÷ the honest bound (sim/oracle.py: a time no "
                                   "run can beat) and, with --planner both, the planner's gain "
                                   "against the bound's own best ÷ nearest-first.")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--count", type=int, help="random arenas (default 20)")
    where.add_argument("--scenarios", metavar="DIR", help="every *.yaml scenario in DIR")
    p.add_argument("--seed", type=int,
                   help="first arena seed (default 0: tuning arenas are seeds 0-999 and "
                        "10000-19999; reported figures name an unspent evaluation block)")
    p.add_argument("--planner", choices=("optimal", "greedy", "both"),
                   help="default optimal")
    p.add_argument("--perception", choices=("render", "model"),
                   help="default model: the fast geometric perception")
    p.add_argument("--world", metavar="WORLD",
                   help=WORLD_HELP + " (default sim.world: realistic)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                   help="worker processes (default: one per core)")
    p.add_argument("--out", metavar="DIR",
                   help="write runs.json, histogram.png, worst.png and each run's files")
    p.add_argument("--failures", metavar="DIR",
                   help="each failed run again into DIR/<planner>-<arena>/: scenario.yaml, "
                        "world.yaml (its robot), run.mcap, trajectory.png, postmortem.md; "
                        "corral sim --scenario DIR/.../scenario.yaml --world "
                        "DIR/.../world.yaml makes it again to the bit. DIR/runs.json gets "
                        "every run, for --compare")
    p.add_argument("--compare", metavar="RUNS.json",
                   help="run the arenas, world, perception and planners of an earlier bench's "
                        "runs.json (its --out) with these settings, and pair the runs: the "
                        "flips each way with their classes, McNemar's exact p, the paired "
                        "time difference")
    p.add_argument("--allow-other-robots", action="store_true",
                   help="with --compare: pair the runs even where the settings give an arena "
                        "another robot than the earlier bench's (refused otherwise); the "
                        "report then says how many pairs are unlike")
    p.add_argument("--link", choices=("local", "tcp"), default="local",
                   help="the controller's myRIO link: local (in-process, the same frames, "
                        "default) or tcp (loopback, as corral sim); the same runs to the bit")
    p.add_argument("--json", action="store_true", help="print the statistics as JSON")
    add_ray(p)
    add_config(p)
    p.set_defaults(func=handle)


def _overlay(args: argparse.Namespace) -> dict[str, Any]:
    """The bench's settings as an overlay: its ``--config`` file, then a ``--world`` file."""
    from corral.config import merged, read_yaml
    from corral.trees.cli.options import world_overlay

    data: dict[str, Any] = {}
    if args.config:
        read = read_yaml(Path(args.config), SettingsError)
        data = read if isinstance(read, dict) else {}
    if args.world:
        data = merged(data, world_overlay(args.world)[1] or {})
    return data


def _earlier(args: argparse.Namespace) -> dict[str, list[dict[str, Any]]]:
    """``--compare``'s runs.json, checked; its arenas and world replace the options."""
    given = [f"--{k}" for k in FROM_RUNS if getattr(args, k) is not None]
    if given:
        raise SettingsError(f"bench --compare: {given[0]} comes from {args.compare} "
                            "(the same arenas, world, perception and planners); drop it")
    path = Path(args.compare)
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise SettingsError(f"{path}: expected a runs.json that corral bench --out wrote "
                            f"({exc})") from None
    runs = [r for rs in data.values() for r in rs] if isinstance(data, dict) else []
    if not runs or not all(isinstance(r, dict) and "arena" in r and "perception" in r
                           for r in runs):
        raise SettingsError(f"{path}: expected a runs.json with each run's arena (written by "
                            "corral bench --out since the post-mortems)")
    if len({(r["world"], r["perception"]) for r in runs}) > 1:
        raise SettingsError(f"{path}: its runs mix worlds or perceptions")
    return data


def _what_to_run(args: argparse.Namespace, earlier: dict[str, list[dict[str, Any]]] | None
                 ) -> tuple[Any, list[Any], list[PlannerMode]]:
    """The settings, arenas and planners: the options', or those of ``--compare``'s runs."""
    import dataclasses

    from corral.behaviours.algorithms.order import planner_mode
    from corral.trees.tools.bench import scenarios_from

    if earlier is None:
        for key, value in DEFAULTS.items():
            if getattr(args, key) is None:
                setattr(args, key, value)
        if args.count < 1:
            raise SettingsError("bench: --count takes a whole number of at least 1")
        settings = with_overrides(settings_from(args), args)
        planners = [planner_mode(args.planner)] if args.planner != "both" else \
            [planner_mode("optimal"), planner_mode("greedy")]
        return settings, scenarios_from(args.count, args.seed, args.scenarios), planners
    from corral.sim.config import WorldProfile
    from corral.trees.tools.failures import arena_of

    settings = with_overrides(settings_from(args), args)
    first = next(r for rs in earlier.values() for r in rs)
    sim = dataclasses.replace(settings.sim, world=first["world"],
                              perception=first["perception"])
    if first["world"] == "fitted":  # a world file: its profile came with each run
        sim = dataclasses.replace(sim, worlds=dataclasses.replace(
            sim.worlds, fitted=WorldProfile(**first["profile"])))
    planners = [planner_mode(name) for name in earlier]
    return dataclasses.replace(settings, sim=sim), \
        [arena_of(r) for r in earlier[planners[0]]], planners


def _check_pairs(earlier: dict[str, list[dict[str, Any]]], settings: Any,
                 scenarios: list[Any], args: argparse.Namespace) -> None:
    """Refuses (one line, the first arena named) a rerun whose robot differs from the earlier's.

    A ``--config`` that touches ``sim.`` draws each robot anew: the pair would be two robots.
    """
    from corral.trees.tools.bench import expected_profile, robot_settings
    from corral.trees.tools.compare import robots_differ

    if args.allow_other_robots:
        return
    robot = json.loads(json.dumps(robot_settings(settings.sim)))  # as runs.json holds it
    for run, scenario in zip(next(iter(earlier.values())), scenarios, strict=True):
        if robots_differ(run, {"profile": expected_profile(settings.sim, scenario),
                               "robot": robot}):
            raise SettingsError(f"bench --compare: arena {run['scenario']} would run on another "
                                f"robot than in {args.compare} (the settings change "
                                "sim.*); pass --allow-other-robots to pair them anyway")


def handle(args: argparse.Namespace) -> int:
    """Runs the missions in parallel and prints their table (or JSON).

    The figures (runs.json, table.md, the table or JSON) are written and printed first; then
    --compare's pairing, --failures' folders, and last the pictures, each of which can only
    cost a warning line. With --json, stdout holds the JSON alone.
    """
    from corral.trees.tools.bench import run_bench, write_figures
    from corral.trees.tools.bench_pictures import write_pictures
    from corral.trees.tools.bench_stats import stats, table

    earlier = _earlier(args) if args.compare else None
    settings, scenarios, planners = _what_to_run(args, earlier)
    if args.jobs < 1:
        raise SettingsError("bench: --jobs takes a whole number of at least 1")
    if earlier is not None:
        _check_pairs(earlier, settings, scenarios, args)
    notes = sys.stderr if args.json else sys.stdout  # every line that is not the JSON
    out = Path(args.out) if args.out else None
    runs_by_planner = run_bench(settings, scenarios, planners, args.jobs, out, ray=args.ray,
                                link=args.link)
    if out is not None:
        write_figures(runs_by_planner, out)
    if args.json:
        print(json.dumps({p: stats(runs) for p, runs in runs_by_planner.items()}), flush=True)
    else:
        print(f"{len(scenarios)} arenas, {settings.sim.perception} perception, "
              f"{settings.sim.world} world")
        print(table(runs_by_planner), end="", flush=True)
    if earlier is not None:
        _compare(args, earlier, runs_by_planner, out, notes)
    if args.failures:
        from corral.trees.tools.failures import write_failures

        folders = write_failures(runs_by_planner, settings, Path(args.failures), args.jobs,
                                 _overlay(args), args.ray)
        print(f"failures: {len(folders)} folders in {args.failures} "
              "(each: postmortem.md says how to make it again)", file=notes)
    if out is not None:
        drawn = write_pictures(runs_by_planner, out)
        print(f"runs: {out / 'runs.json'}  table: {out / 'table.md'}  pictures: "
              f"{', '.join(str(p) for p in drawn) or 'none'}", file=notes)
    return 0


def _compare(args: argparse.Namespace, earlier: dict[str, list[dict[str, Any]]],
             runs_by_planner: dict[str, list[dict[str, Any]]], out: Path | None,
             notes: TextIO) -> None:
    """--compare's report per planner, printed to ``notes`` and written beside the figures."""
    from corral.trees.tools.compare import compare, report, unlike_robots

    for planner in earlier:
        unlike = unlike_robots(earlier[planner], runs_by_planner[planner])
        text = report(compare(earlier[planner], runs_by_planner[planner]),
                      f"{planner}, against {args.compare}", unlike)
        print(text, end="", file=notes)
        for folder in (f for f in (out, args.failures) if f is not None):
            Path(folder).mkdir(parents=True, exist_ok=True)
            (Path(folder) / f"compare-{planner}.md").write_text(text)
