"""``corral bench``: many missions in parallel, in worker processes or on Ray.

Runs the missions and writes their records (runs.json) and table; the statistics are
``bench_stats``, the pictures ``bench_pictures``. The figures are compared with the greedy
baseline and the honest bound (sim/oracle.py).
"""

from __future__ import annotations

import dataclasses
import json
import multiprocessing
import os
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from corral.behaviours.algorithms.order import PlannerMode
from corral.sim.config import SimSettings
from corral.sim.oracle import envelope, honest_bound, nearest_first, order_time
from corral.sim.scenario import Scenario, generate, load_scenario
from corral.trees.settings import Settings
from corral.trees.tools.bench_stats import table
from corral.trees.tools.distributed import LOCAL, ray_map

if TYPE_CHECKING:
    from corral.trees.run.simulate import Link



def robot_settings(sim: SimSettings) -> dict[str, Any]:
    """The simulated robot's own settings: two runs pair only if these agree.

    ``sim`` less the world's name, the perception and the fault profiles (a run records its
    drawn profile apart).
    """
    return {f.name: getattr(sim, f.name) for f in dataclasses.fields(sim)
            if f.name not in ("perception", "world", "worlds")}


def expected_profile(sim: SimSettings, scenario: Scenario) -> dict[str, Any] | None:
    """The fault profile a run of ``scenario`` will be drawn with, as its summary records it."""
    return None if sim.world == "ideal" else dataclasses.asdict(sim.profile_for(scenario.seed))


def _worker_core() -> int:
    """This pool worker's own core: worker k (from 1) on core k - 1, round the machine's cores.

    By the worker, not by the task: pinned by the task's index, two workers could share a
    core while the other stood idle.
    """
    identity = multiprocessing.current_process()._identity  # (k,) in a pool's k-th worker
    return ((identity[0] - 1) if identity else 0) % (os.cpu_count() or 1)


def _job(args: tuple[Settings, Scenario, str | None, int | None, Link]) -> dict[str, Any]:
    """Runs one mission in a worker process; in the pool, the worker pinned to its own core.

    Pinned, the tick loop's threads (the TCP link's sender) hand over without crossing
    cores; a Ray task (``pinned`` None) leaves placement to Ray.
    """
    settings, scenario, out, pinned, link = args
    if pinned is not None and hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {_worker_core()})
    from corral.trees.run.simulate import simulate

    result = simulate(settings, scenario, Path(out) if out else None, link=link)
    path = result.robot.world.path  # (t, x, y, yaw): how long it stood still at the end
    end_t, *end_pose = path[-1]
    moved_t = next((t for t, *pose in reversed(path)
                    if max(abs(a - b) for a, b in zip(pose, end_pose, strict=True)) > 0.01),
                   0.0)
    faults = result.robot.world.faults
    gains = faults.gains if faults is not None else (1.0, 1.0, 1.0)  # this run's drive
    greedy = order_time(scenario, envelope(scenario, settings.sim, gains), nearest_first(scenario))
    return {**result.summary, "perception": settings.sim.perception,
            "arena": scenario.to_yaml(), "robot": robot_settings(settings.sim),
            "bound_s": round(honest_bound(scenario, settings.sim, gains), 3),
            "bound_nearest_first_s": round(greedy, 3),
            "still_at_end_s": round(end_t - moved_t, 3),
            "stages_s": {k: round(v, 3) for k, v in sorted(result.stages.items())},
            "stage_bounds_s": {k: round(v, 3) for k, v in sorted(result.stage_bounds.items())},
            "picture": (
        str(Path(out) / "trajectory.png") if out else None)}


def _progress(done: int, total: int, started: float, stream: TextIO, tty: bool) -> None:
    """On a terminal one line, updated in place, with the time left; else a line a run."""
    rate = done / max(1e-9, time.monotonic() - started)
    left = (total - done) / rate if rate > 0 else 0.0
    if tty:
        bar = "#" * int(30 * done / total)
        stream.write(f"\r[{bar:<30}] {done}/{total}  {rate:.1f} runs/s  {left:.0f} s left ")
        if done == total:
            stream.write("\n")
    else:
        stream.write(f"bench: {done}/{total} runs done\n")
    stream.flush()


def missions(work: Sequence[tuple[Settings, Scenario, str | None]], jobs: int,
             ray: str | None = None, stream: TextIO = sys.stderr,
             link: Link = "local") -> list[dict[str, Any]]:
    """Each (settings, arena, run folder) as one mission, in ``work``'s order.

    In ``jobs`` processes of this machine, or as Ray tasks (``ray``: an address, or
    ``LOCAL``); progress on ``stream`` as missions complete. ``link``: the controller's
    myRIO link, ``local`` (in-process, the benches' default) or ``tcp`` (loopback, as
    ``corral sim``); both give the same runs to the bit.
    """
    started, tty = time.monotonic(), stream.isatty()

    def done(n: int) -> None:
        _progress(n, len(work), started, stream, tty)
    if ray is not None:
        return ray_map(_job, [(*w, None, link) for w in work], None if ray == LOCAL else ray, done,
                       cpus=jobs)
    results: list[dict[str, Any]] = []
    with multiprocessing.get_context("spawn").Pool(max(1, jobs)) as pool:
        for r in pool.imap(_job, [(*w, k, link) for k, w in enumerate(work)]):
            results.append(r)
            done(len(results))
    return results


def run_bench(settings: Settings, scenarios: list[Scenario], planners: list[PlannerMode],
              jobs: int,
              out: Path | None, stream: TextIO = sys.stderr,
              ray: str | None = None, link: Link = "local") -> dict[str, list[dict[str, Any]]]:
    """Runs every scenario with every planner, in ``jobs`` processes or on Ray."""
    work = []
    for planner in planners:
        ps = dataclasses.replace(settings,
                                 planner=dataclasses.replace(settings.planner, mode=planner))
        for scenario in scenarios:
            run_dir = str(out / "runs" / f"{planner}-{scenario.name}") if out else None
            work.append((ps, scenario, run_dir))
    results = missions(work, jobs, ray, stream, link)
    return {p: [r for r in results if r["planner"] == p] for p in planners}


def scenarios_from(count: int, seed: int, folder: str | None) -> list[Scenario]:
    """The arenas to run: ``count`` seeds from ``seed``, or every file in ``folder``."""
    if folder:
        files = sorted(Path(folder).glob("*.yaml"))
        if not files:
            from corral.sim.scenario import ScenarioError
            raise ScenarioError(f"{folder}: no scenario files (*.yaml) in this folder")
        return [load_scenario(f) for f in files]
    return [generate(seed + k) for k in range(count)]


def write_runs(runs_by_planner: dict[str, list[dict[str, Any]]], out: Path) -> None:
    """``out/runs.json``: every run's record, for a later ``corral bench --compare``."""
    out.mkdir(parents=True, exist_ok=True)
    (out / "runs.json").write_text(json.dumps(runs_by_planner, indent=1) + "\n")


def write_figures(runs_by_planner: dict[str, list[dict[str, Any]]], out: Path) -> None:
    """``out/runs.json`` and ``out/table.md``: the figures, written before any picture."""
    write_runs(runs_by_planner, out)
    (out / "table.md").write_text(table(runs_by_planner))
