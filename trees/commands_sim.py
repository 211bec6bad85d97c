"""The simulator's commands: ``corral sim``, ``bench`` and ``tree``."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from corral.config import key_name
from corral.trees.args import live_host, settings_from, with_overrides
from corral.trees.settings import SettingsError


def cmd_sim(args: argparse.Namespace) -> int:
    """``corral sim``."""
    import json

    from corral.sim.scenario import generate, load_scenario
    from corral.trees.simulate import simulate

    settings = with_overrides(settings_from(args), args)
    scenario = load_scenario(args.scenario) if args.scenario else generate(args.seed)
    out = Path(args.out) if args.out else Path("runs") / scenario.name
    if args.real_time and not args.live:
        raise SettingsError("--real-time: goes with --live (paces the run for a viewer)")
    result = simulate(settings, scenario, out, live=args.live, real_time=args.real_time,
                      live_host=live_host(args))
    s = result.summary
    if args.json:
        print(json.dumps(s))
    else:
        verdict = "SUCCESS" if s["success"] else "FAILED"
        print(f"{s['scenario']}: {verdict} in {s['time_s']:.1f} s simulated ({s['ticks']} ticks, "
              f"{s['planner']} planner, {settings.sim.perception} perception, {s['world']} world)")
        print(f"  blue collected {s['blue_collected']}, delivered {s['blue_delivered']}; "
              f"red collected {s['red_collected']}, touched {s['red_touched']}; "
              f"wall hits {s['wall_hits']}")
        print(f"  {s['reason']}")
        print(f"  picture: {out / 'trajectory.png'}   log: {out / 'ticks.jsonl'}")
        if settings.log.mcap:
            print(f"  Foxglove: {out / 'run.mcap'} (layout: docs/foxglove-layout.json)")
    return 0 if s["success"] else 1


def apply_statuses(root: Any, statuses: object, path: object) -> None:
    """Sets each named behaviour's status from a tree.json snapshot.

    Set each named behaviour's status from a tree.json snapshot; a file that is not one
    is a one-line SettingsError naming it.
    """
    from py_trees.common import Status

    names = [s.name for s in Status]
    if not isinstance(statuses, dict):
        raise SettingsError(f"{path}: expected a mapping of behaviour names to statuses, got "
                            f"{type(statuses).__name__}")
    for name, status in statuses.items():
        if status not in names:
            raise SettingsError(f"{path}: {key_name(name)}: expected one of {', '.join(names)}, "
                                f"got {status!r}")
    for node in root.iterate():
        if node.name in statuses:
            node.status = Status[statuses[node.name]]


def load_statuses(root: Any, path: Path) -> None:
    """Read a tree.json snapshot into the tree's statuses; one line if it is not one."""
    import json

    try:
        statuses = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise SettingsError(f"{path}: expected a tree.json snapshot from 'corral sim --out': "
                            f"{' '.join(str(exc).split())}") from None
    apply_statuses(root, statuses, path)


def contract_text() -> str:
    """The blackboard contract as text: each key, its type, its writers and its readers."""
    from corral.behaviours.blackboard import KEYS

    lines = []
    for key in sorted(KEYS, key=lambda k: k.name):
        kind = key.type if isinstance(key.type, str) else key.type.__name__
        lines += [f"{key.name}  ({kind})  {key.why}",
                  f"    written by {', '.join(key.writers)}",
                  f"    read by    {', '.join(key.readers)}"]
    return "\n".join(lines)


def cmd_tree(args: argparse.Namespace) -> int:
    """``corral tree``."""
    import py_trees

    from corral.trees.mission import create_mission_tree

    root = create_mission_tree(settings_from(args))
    if args.blackboard:
        print(contract_text())
        return 0
    if args.status:
        load_statuses(root, Path(args.status))
    if args.dot:
        Path(args.dot).write_text(py_trees.display.dot_tree(root).to_string())
        print(f"wrote {args.dot}")
        return 0
    show = bool(args.status)
    text = py_trees.display.ascii_tree(root, show_status=show) if args.ascii else \
        py_trees.display.unicode_tree(root, show_status=show)
    print(text)
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    """``corral bench``."""
    import json

    from corral.trees.bench import run_bench, scenarios_from, stats, table, write_outputs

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
