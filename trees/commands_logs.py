"""``corral replay`` and ``corral fit-world``: from a run's log back to the tree and the world."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

from corral.trees.settings import SettingsError, load_settings


def cmd_replay(args: argparse.Namespace) -> int:
    """``corral replay``: 0 when every command replayed is the logged one, 1 otherwise."""
    from corral.trees.replay import read_run, replay, tree_at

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


def log_paths(given: list[str]) -> list[Path]:
    """run.mcap files: those named, and every one under a folder named."""
    out: list[Path] = []
    for text in given:
        path = Path(text)
        if path.is_dir() and not (path / "run.mcap").is_file():
            found = sorted(path.rglob("run.mcap"))
            if not found:
                raise SettingsError(f"{path}: no run.mcap in this folder or below it")
            out += found
        else:
            out.append(path)
    return out


def cmd_fit_world(args: argparse.Namespace) -> int:
    """``corral fit-world``: the table, and the world file with --out."""
    import time

    import yaml

    from corral.trees.args import WORLDS
    from corral.trees.fit_world import fit_world, overlay, table
    from corral.trees.replay import read_run

    settings = load_settings(args.config)
    base_name = args.base or settings.sim.world
    if base_name not in WORLDS or base_name == "varied":
        named = ", ".join(w for w in WORLDS if w != "varied")
        raise SettingsError(f"--base: expected one of {named} (what the logs cannot show is "
                            f"kept from it), got {base_name!r}")
    base = getattr(settings.sim.worlds, base_name)
    started = time.perf_counter()
    paths = log_paths(args.logs)
    runs = [read_run(p, topics=("/run", "/tick")) for p in paths]  # never the sim's truth
    fit = fit_world(runs, base)
    print(table(fit, base_name, base))
    print(f"fitted {len(runs)} logs in {time.perf_counter() - started:.1f} s")
    if args.out:
        out = Path(args.out)
        notes = "\n".join(f"#   {k}: {e.value:.5g} ± {e.pm:.2g} (n={e.n})"
                          for k, e in fit.estimates.items())
        some = ", ".join(str(p) for p in paths[:3]) + (", ..." if len(paths) > 3 else "")
        out.write_text(f"# corral fit-world: a world fitted from {len(runs)} logs ({some});"
                       f"\n# what the logs cannot show is {base_name}'s. Use: corral bench "
                       f"--world {out} (or --config {out} --world fitted)\n{notes}\n"
                       + yaml.safe_dump(overlay(fit), sort_keys=False))
        print(f"wrote {out}: corral bench/sim/tune --world {out}")
    return 0


def add_parsers(sub: argparse._SubParsersAction,
                add_config: Callable[[argparse.ArgumentParser], None]) -> None:
    """The ``replay`` and ``fit-world`` subcommands; ``add_config`` adds the usual --config."""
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
    p.set_defaults(func=cmd_replay)

    p = sub.add_parser("fit-world", help="estimate a world profile from runs' logs",
                       description="Estimates, from run.mcap logs of corral run (or corral "
                                   "sim), how the robot and its camera err: the camera's "
                                   "latency, drops and stalls, the detector's misses and false "
                                   "blobs, the range noise, the drive's gain per axis and yaw "
                                   "drift, and the camera's mounting, each with its ±. It "
                                   "reads only what a real robot's log holds (never the "
                                   "simulator's truth), prints the fit beside the base world "
                                   "and, with --out, writes a world file for corral bench, sim "
                                   "and tune (--world FILE).")
    p.add_argument("logs", nargs="+", metavar="LOG",
                   help="run.mcap files, or folders holding them (searched below)")
    p.add_argument("--out", metavar="FILE", help="write the fitted world here (YAML)")
    p.add_argument("--base", metavar="WORLD",
                   help="the world whose values stand for what the logs cannot show (slip, "
                        "dead band, contact...); default sim.world")
    add_config(p)
    p.set_defaults(func=cmd_fit_world)
