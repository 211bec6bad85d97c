"""``corral tune``: an Optuna search over config keys (trees/tools/tune.py), on tuning arenas."""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import math
import sys
from pathlib import Path
from typing import Any

from corral.config import merged, read_yaml
from corral.trees.cli.options import WORLDS, add_config, add_ray, world_overlay
from corral.trees.settings import SettingsError
from corral.trees.tools.distributed import LOCAL, connected


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``corral tune``'s options."""
    p = sub.add_parser("tune", help="search config keys with Optuna, on tuning arenas",
                       description="An Optuna study (TPE, median pruning) over the config "
                                   "keys of a search-space file, on tuning arenas only. "
                                   "Writes best.yaml (a --config overlay), report.md and "
                                   "history.png; --evaluate runs the defaults and the overlay "
                                   "once on an evaluation block. Needs pip install -e "
                                   "'.[scale]'. Example space: docs/tune-space.yaml.")
    p.add_argument("--space", required=True, metavar="FILE",
                   help="YAML: config key → {low, high[, step, log, int]} or {choices}")
    p.add_argument("--trials", type=int, default=50,
                   help="run until the study holds this many finished trials (default 50)")
    p.add_argument("--count", type=int, default=40, help="arenas per trial (default 40)")
    p.add_argument("--seed", type=int, default=0,
                   help="first tuning arena (default 0; the arenas must lie in 0-999 or "
                        "10000-19999)")
    p.add_argument("--chunks", type=int, default=4,
                   help="a trial reports after each of this many parts of its arenas, and "
                        "is pruned there when clearly worse (default 4)")
    p.add_argument("--objective", choices=("mean_time", "mean_success_time"),
                   default="mean_time",
                   help="mean_time (default): a failed run counts at the time limit; "
                        "mean_success_time: successes only")
    p.add_argument("--floor", type=float, default=0.95,
                   help="a trial whose success rate is below this is a failure (default 0.95)")
    p.add_argument("--storage", metavar="URL",
                   help="Optuna storage (default sqlite:///OUT/study.db); share one URL "
                        "between machines, or run again to resume")
    p.add_argument("--study", default="corral", help="the study's name (default corral)")
    p.add_argument("--sampler-seed", type=int, default=0,
                   help="the TPE sampler's seed (default 0)")
    p.add_argument("--out", default="runs/tune", metavar="DIR",
                   help="best.yaml, report.md, history.png (default runs/tune)")
    p.add_argument("--evaluate", type=int, metavar="SEED",
                   help="then run the defaults and the overlay on --evaluate-count arenas "
                        "from SEED (the next evaluation block), once")
    p.add_argument("--evaluate-count", type=int, default=200)
    p.add_argument("--perception", choices=("render", "model"), default="model")
    p.add_argument("--world", metavar="WORLD", default="varied",
                   help="the world the trials run in: " + ", ".join(WORLDS) + " or a world "
                        "file from corral fit-world (default varied: a new robot each arena, "
                        "so that what is tuned holds on robots it was not tuned on)")
    p.add_argument("--jobs", type=int, default=2, help="missions at once (default 2)")
    p.add_argument("--pool", action="store_true",
                   help="the process pool even when Ray is installed")
    add_ray(p)
    add_config(p)
    p.set_defaults(func=handle)


def handle(args: argparse.Namespace) -> int:
    """Runs the Optuna study, writes best.yaml, report.md and history.png, prints the report."""
    if importlib.util.find_spec("optuna") is None:
        raise SettingsError("tune: Optuna is not installed; install the scale extra: "
                            "pip install -e '.[scale]'")
    from corral.trees.tools.tune import (
        Study,
        evaluate,
        load_space,
        report,
        search,
        tuning_arenas,
    )

    if args.trials < 1 or args.chunks < 1 or args.jobs < 1 or not 0.0 <= args.floor <= 1.0:
        raise SettingsError("tune: --trials, --chunks and --jobs take a whole number of at "
                            "least 1, --floor a fraction in [0, 1]")
    space = load_space(Path(args.space), args.config)
    arenas = tuning_arenas(args.seed, args.count)
    world, fitted = world_overlay(args.world)
    base = merged(fitted or {}, {"sim": {"perception": args.perception, "world": world}})
    ray = args.ray if args.ray is not None else \
        None if args.pool or importlib.util.find_spec("ray") is None else LOCAL
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    storage = args.storage or f"sqlite:///{(out / 'study.db').resolve()}"
    study_def = Study(space, arenas, args.config, base, args.objective, args.floor,
                      args.chunks, args.jobs, ray)
    where = "Ray" if ray is not None else f"{args.jobs} processes"
    print(f"tune: study {args.study!r} in {storage}, {len(space)} keys, arenas "
          f"{args.seed}-{args.seed + args.count - 1}, missions on {where}", flush=True)
    with connected(None if ray == LOCAL else ray, args.jobs) if ray is not None \
            else contextlib.nullcontext():
        study = search(study_def, args.trials, storage, args.study, args.sampler_seed,
                       on_trial=lambda t: print(_line(t), flush=True))
        user = read_yaml(Path(args.config), SettingsError) if args.config else None
        text = report(study, space, out, user or {})  # the --config file, plus the best
        if args.evaluate is not None:
            text += "\n" + evaluate(study_def, study.best_params, args.evaluate,
                                    args.evaluate_count)
            (out / "report.md").write_text(text)
    sys.stdout.write(text)
    print(f"best overlay: {out / 'best.yaml'}  report: {out / 'report.md'}  history: "
          f"{out / 'history.png'}")
    return 0


def _short(key: str) -> str:
    """A config key's last two parts: ``track.far_m`` for behaviours.track.far_m."""
    return ".".join(key.split(".")[-2:])


def _line(trial: Any) -> str:
    """One trial as a progress line."""
    values = ", ".join(f"{_short(k)}={v:.3g}" if isinstance(v, float) else f"{_short(k)}={v}"
                       for k, v in trial.params.items())
    state = trial.state.name.lower()
    last = trial.value if trial.value is not None else \
        trial.intermediate_values[max(trial.intermediate_values)] \
        if trial.intermediate_values else math.nan
    value = f"{last:.3f}" + (f" after {trial.user_attrs.get('runs', '?')} arenas"
                             if state == "pruned" else "")
    return f"trial {trial.number}: {state} {value}  ({values})"
