"""What every benchmark judges by: each goal checked where its figure is printed.

A benchmark that prints a goal must fail when the goal is missed, or its runs disagree:
``Goals.check`` records each one and says ``met`` or ``MISSED`` for the printed line, and
``Goals.exit`` ends the script with 1 if any was missed.
"""

from __future__ import annotations

import sys


class Goals:
    """The goals one benchmark measured, and the exit code they give."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.checked: list[tuple[str, bool]] = []

    def check(self, met: bool, goal: str) -> str:
        """Records ``goal`` as met or not; ``met`` or ``MISSED``, for the printed line."""
        self.checked.append((goal, bool(met)))
        return "met" if met else "MISSED"

    @property
    def missed(self) -> list[str]:
        """The goals not met, in the order checked."""
        return [goal for goal, met in self.checked if not met]

    def exit(self) -> None:
        """Prints the verdict and exits: 0 when every goal was met, else 1."""
        missed = self.missed
        print(f"{self.name}: {len(self.checked) - len(missed)} of {len(self.checked)} goals met"
              + (f"; MISSED: {'; '.join(missed)}" if missed else ""))
        sys.exit(1 if missed or not self.checked else 0)


def side_by_side_options(ap, count: int, against: str) -> None:  # noqa: ANN001
    """The options of a benchmark that runs this version beside an earlier one.

    ``--count`` arenas from ``--seed`` (tuning arenas), ``--jobs`` workers, and
    ``--against``, the git revision measured beside this one (default ``against``).
    """
    ap.add_argument("--count", type=int, default=count, help=f"arenas (default {count})")
    ap.add_argument("--seed", type=int, default=500, help="first tuning arena (default 500)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--against", default=against,
                    help=f"the git revision to measure against (default {against})")


def tuning_missions(name: str, doc: str, worlds: list[str]):  # noqa: ANN201
    """Each world's whole missions on tuning arenas (model perception), from the command line.

    ``--count`` arenas from ``--seed`` in each of ``--worlds`` (default ``worlds``), with
    ``--jobs`` workers; exits with one line when a seed is not a tuning arena. Yields
    (world, seeds, runs), the runs as ``corral bench`` records them.
    """
    import argparse
    import os

    from corral.sim.scenario import generate, is_tuning_seed
    from corral.trees.settings import load_settings
    from corral.trees.tools.bench import run_bench

    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--count", type=int, default=500, help="arenas per world (default 500)")
    ap.add_argument("--seed", type=int, default=10000)
    ap.add_argument("--worlds", nargs="+", default=worlds)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    seeds = range(args.seed, args.seed + args.count)
    if not all(is_tuning_seed(s) for s in seeds):
        sys.exit(f"{name}: seeds {seeds.start}-{seeds.stop - 1} are not all tuning arenas "
                 "(0-999, 10000-19999)")
    for world in args.worlds:
        settings = load_settings(extra={"sim": {"world": world, "perception": "model"}})
        with open(os.devnull, "w") as quiet:
            runs = run_bench(settings, [generate(s) for s in seeds], ["optimal"], args.jobs,
                             None, stream=quiet)["optimal"]
        yield world, seeds, runs
