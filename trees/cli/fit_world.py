"""``corral fit-world``: a world profile fitted to runs' logs (trees/tools/fit_world.py)."""

from __future__ import annotations

import argparse
from pathlib import Path

from corral.trees.cli.options import add_config
from corral.trees.settings import SettingsError, load_settings


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``corral fit-world``'s options."""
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
    p.set_defaults(func=handle)


def handle(args: argparse.Namespace) -> int:
    """Fits the logs and prints the fit beside the base world; --out writes the world file."""
    import time

    import yaml

    from corral.trees.cli.options import WORLDS
    from corral.trees.logs.reader import read_run
    from corral.trees.tools.fit_world import fit_world, overlay, table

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
