"""``corral bench --failures DIR``: each failed run as a folder that makes it again.

Each failed run gets ``DIR/<planner>-<arena>/`` with its scenario file, its robot as a world
file (the profile it was drawn with, with the bench's settings), the run's logs (run.mcap,
ticks.jsonl, summary.json, trajectory.png) and ``postmortem.md``: the class, the evidence and
the one command that makes the same run again to the bit.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import sys
from pathlib import Path
from typing import Any, TextIO

import yaml

from corral.config import merged
from corral.sim.scenario import Scenario, parse
from corral.trees.settings import Settings
from corral.trees.tools.bench import missions, write_runs
from corral.trees.tools.bench_stats import failure_class

SAME_RUN = ("success", "time_s", "blue_collected", "blue_delivered", "red_collected",
            "red_touched", "wall_hits", "ticks", "reason", "failure", "profile")
"""The summary's fields that a run made again must give to the bit (``world`` is renamed)."""


def arena_of(run: dict[str, Any]) -> Scenario:
    """The arena a bench run was on, from its runs.json record."""
    return parse(yaml.safe_load(run["arena"]), f"run {run['scenario']}")


def world_file(run: dict[str, Any], settings: Settings,
               overlay: dict[str, Any] | None) -> dict[str, Any]:
    """A ``--world`` file for this run's robot: its drawn profile as ``sim.worlds.fitted``.

    The bench's own overlay (``--config``, a ``--world`` file) and its perception and planner
    go in too, so ``corral sim --scenario ... --world`` needs nothing else.
    """
    profile = run["profile"] if run.get("profile") is not None else \
        dataclasses.asdict(settings.sim.worlds.ideal)
    own = {"sim": {"perception": run["perception"], "worlds": {"fitted": profile}},
           "planner": {"mode": run["planner"]}}
    return merged(copy.deepcopy(overlay or {}), own)


def reproduce_command(folder: Path, world: str) -> str:
    """The one command that makes the run again."""
    if world == "ideal":  # the ideal robot has no faults at all, not a profile of zeros
        return (f"corral sim --scenario {folder / 'scenario.yaml'} --config "
                f"{folder / 'world.yaml'} --world ideal --out {folder / 'again'}")
    return (f"corral sim --scenario {folder / 'scenario.yaml'} --world "
            f"{folder / 'world.yaml'} --out {folder / 'again'}")


def write_failures(runs_by_planner: dict[str, list[dict[str, Any]]], settings: Settings,
                   folder: Path, jobs: int, overlay: dict[str, Any] | None = None,
                   ray: str | None = None, stream: TextIO = sys.stderr) -> list[Path]:
    """Runs every failed mission again with its logs into a folder of its own.

    Returns the folders. ``folder/runs.json`` gets every run of the bench (as ``--out``'s
    does, without every run's logs), for a later ``--compare``. A run that does not come out
    the same the second time is a determinism bug: it raises.
    """
    write_runs(runs_by_planner, folder)
    failed = [r for runs in runs_by_planner.values() for r in runs if not r["success"]]
    work: list[tuple[Settings, Scenario, str]] = []
    for run in failed:
        planned = dataclasses.replace(settings, planner=dataclasses.replace(
            settings.planner, mode=run["planner"]))
        work.append((planned, arena_of(run), str(folder / f"{run['planner']}-{run['scenario']}")))
    again = missions(work, jobs, ray, stream)
    out = []
    for run, redo, (_, arena, where) in zip(failed, again, work, strict=True):
        path = Path(where)
        differs = [k for k in SAME_RUN if run.get(k) != redo.get(k)]
        if differs:
            raise RuntimeError(f"{run['scenario']}: ran again, {differs[0]} differs "
                               f"({run.get(differs[0])!r} then {redo.get(differs[0])!r})")
        (path / "scenario.yaml").write_text(arena.to_yaml())
        (path / "world.yaml").write_text(
            "# corral bench --failures: this run's robot (sim.worlds.fitted: the profile it was"
            "\n# drawn with) and the bench's settings; use it as corral sim --world FILE\n" +
            yaml.safe_dump(world_file(run, settings, overlay), sort_keys=False))
        (path / "postmortem.md").write_text(
            f"# {run['scenario']}: failed ({run['planner']} planner, {run['perception']} "
            f"perception, {run['world']} world)\n\n"
            f"**{failure_class(run)}**: {(run.get('failure') or {}).get('evidence', run['reason'])}"
            f"\n\n- time {run['time_s']} s, blue delivered {run['blue_delivered']}, red "
            f"touched {run['red_touched']}, red collected {run['red_collected']}, wall hits "
            f"{run['wall_hits']}\n- again, to the bit: `{reproduce_command(path, run['world'])}`"
            "\n- files: scenario.yaml, world.yaml, summary.json, ticks.jsonl, run.mcap "
            "(Foxglove), trajectory.png, tree.json\n")
        (path / "failure.json").write_text(json.dumps(
            {"class": failure_class(run), "summary": {k: run.get(k) for k in SAME_RUN}},
            indent=1) + "\n")
        out.append(path)
    return out
