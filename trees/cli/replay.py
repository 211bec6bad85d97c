"""``corral replay``: the mission tree ticked again on a run's log (trees/tools/replay.py)."""

from __future__ import annotations

import argparse

from corral.trees.settings import SettingsError, load_settings


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``corral replay``'s options."""
    p = sub.add_parser("replay", help="tick the mission tree again on a run's logged inputs",
                       description="Re-ticks the mission tree on what a run's run.mcap says "
                                   "the tree read each tick (the Observation, the clock, the "
                                   "link), with the settings the run had, and checks every "
                                   "command against the logged one to the bit (exit 0 when "
                                   "all are the same, 1 otherwise). With --config, the first "
                                   "tick where the command differs, and what each node did "
                                   "there. Works on logs of corral sim and corral run.")
    p.add_argument("log", metavar="RUN.mcap", help="a run.mcap (or the folder holding it)")
    p.add_argument("--config", metavar="FILE",
                   help="replay with config/default.yaml and this overlay instead of the "
                        "settings the run had")
    p.add_argument("--at", type=float, metavar="T",
                   help="stop at T s of the run's clock and print the tree there with its "
                        "statuses and the blackboard")
    p.add_argument("--until", type=float, metavar="T", help="replay only up to T s")
    p.set_defaults(func=handle)


def handle(args: argparse.Namespace) -> int:
    """Replays the log; 0 when every command is the logged one to the bit, 1 otherwise."""
    from corral.trees.logs.reader import read_run
    from corral.trees.tools.replay import replay, tree_at

    for option in ("at", "until"):
        value = getattr(args, option)
        if value is not None and value < 0:
            raise SettingsError(f"--{option}: expected a time in seconds of at least 0, "
                                f"got {value}")
    data = read_run(args.log)
    settings = load_settings(args.config) if args.config else data.settings()
    origin = data.run.get("origin", "?")
    scenario = data.run.get("scenario") or "the robot"
    result = replay(data, settings, at=args.at, until=args.until)
    which = f"settings {settings.source}" if args.config else "the settings it ran with"
    print(f"{data.path}: {origin} run of {scenario}, {len(data.ticks)} ticks logged; "
          f"replayed {result.ticks} with {which}")
    print(f"  {result.same} of {result.ticks} commands the same to the bit "
          f"({100.0 * result.same / max(1, result.ticks):.1f} %)")
    if result.first is not None:
        print(result.first.text())
    if args.at is not None:
        print(tree_at(result))
    return 0 if result.first is None else 1
