"""``corral sim``: one mission in the embedded world (trees/run/simulate.py), and its summary."""

from __future__ import annotations

import argparse
from pathlib import Path

from corral.trees.cli.options import (
    WORLD_HELP,
    add_config,
    add_live_host,
    live_host,
    settings_from,
    with_overrides,
)
from corral.trees.settings import SettingsError


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``corral sim``'s options."""
    p = sub.add_parser("sim", help="run the whole mission in the embedded simulated world",
                       description="Runs the mission tree against the embedded world: rendered "
                                   "RGB-D frames through the real detector, commands over TCP "
                                   "to a simulated myRIO. Exits 0 when the mission succeeds.")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scenario", metavar="FILE", help="arena to run (scenario YAML)")
    where.add_argument("--seed", type=int, default=1,
                       help="random legal arena from this seed (default 1)")
    p.add_argument("--planner", choices=("optimal", "greedy"), help="override planner.mode")
    p.add_argument("--perception", choices=("render", "model"),
                   help="render: images + detector (default); model: geometric, much faster")
    p.add_argument("--world", metavar="WORLD",
                   help=WORLD_HELP + " (default sim.world: realistic); ideal is the perfect "
                        "robot")
    p.add_argument("--out", metavar="DIR",
                   help="where summary.json, ticks.jsonl, tree.json, trajectory.png and "
                        "run.mcap (open it in Foxglove) go (default runs/<scenario>)")
    p.add_argument("--json", action="store_true", help="print only the summary, as JSON")
    p.add_argument("--live", action="store_true",
                   help="serve the run.mcap channels live on 127.0.0.1:<log.live_port> for "
                        "Foxglove (Open connection, Foxglove WebSocket)")
    add_live_host(p)
    p.add_argument("--real-time", action="store_true",
                   help="with --live: simulated seconds take wall seconds, so you can watch")
    add_config(p)
    p.set_defaults(func=handle)


def handle(args: argparse.Namespace) -> int:
    """Runs one mission in the embedded world and prints its summary; 0 when it succeeded."""
    import json

    from corral.sim.scenario import generate, load_scenario
    from corral.trees.run.simulate import simulate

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
