"""``corral bench``: many missions in parallel, their statistics and pictures.

``corral bench``: many missions in parallel, their statistics against the greedy baseline
and the honest bound (sim/oracle.py), and pictures of the distribution and of the worst runs.
"""

from __future__ import annotations

import dataclasses
import json
import math
import multiprocessing
import os
import statistics
import sys
import time
from collections import Counter
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

import cv2
import numpy as np

from corral.behaviours.algorithms.order import PlannerMode
from corral.behaviours.base import STAGES
from corral.sim.config import SimSettings
from corral.sim.oracle import envelope, honest_bound, nearest_first, order_time
from corral.sim.scenario import Scenario, generate, load_scenario
from corral.trees.settings import Settings
from corral.trees.tools.distributed import LOCAL, ray_map

if TYPE_CHECKING:
    from corral.trees.run.simulate import Link


def wilson(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """95 % Wilson score interval of a success rate; honest near 0 % and 100 %."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def percentile(values: Sequence[float], q: float) -> float:
    """Linear-interpolation percentile (numpy's default), q in [0, 100]."""
    if not values:
        return math.nan
    ordered = sorted(values)
    pos = (len(ordered) - 1) * q / 100
    lo, hi = math.floor(pos), math.ceil(pos)
    return ordered[lo] + (ordered[hi] - ordered[lo]) * (pos - lo)


def stats(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """The statistics of a set of runs: success with its interval, times, touches, reasons."""
    times = [r["time_s"] for r in runs]
    ok = sum(r["success"] for r in runs)
    won = [r for r in runs if r["success"]]
    lo, hi = wilson(ok, len(runs))
    return {"runs": len(runs), "success": ok, "success_rate": ok / len(runs) if runs else 0.0,
            "success_ci95": [lo, hi], "mean_s": statistics.fmean(times),
            "mean_success_s": statistics.fmean([r["time_s"] for r in runs if r["success"]])
            if ok else math.nan,
            "median_s": percentile(times, 50), "p90_s": percentile(times, 90),
            "red_touched": sum(r["red_touched"] for r in runs),
            "red_collected": sum(r["red_collected"] for r in runs),
            "wall_hits": sum(r["wall_hits"] for r in runs),
            "stuck_at_limit": sum(1 for r in runs if not r["success"]
                                  and failure_class(r) == "time limit"
                                  and r.get("still_at_end_s", 0.0) > 5.0),
            "mean_over_bound": statistics.fmean(r["time_s"] / r["bound_s"] for r in runs),
            "failures": dict(Counter(failure_class(r) for r in runs if not r["success"])),
            "pose_in_2sigma": pose_coverage(runs),
            "failure_seeds": failure_seeds(runs), "stages_s": stage_means(runs),
            "success_stages_s": stage_means(won), "success_bounds_s": stage_means(
                won, "stage_bounds_s"),
            "mean_success_bound_s": statistics.fmean(r["bound_s"] for r in won) if won
            else math.nan}


def pose_coverage(runs: list[dict[str, Any]]) -> float:
    """The share of all ticks whose true position lay inside the pose's 2σ ellipse (NaN: none).

    Weighted by ticks, so a long run counts for its length; 86.5 % is an honest Gaussian's.
    """
    told = [(r["pose"]["in_2sigma"], r["ticks"]) for r in runs if r.get("pose")]
    ticks = sum(n for _, n in told)
    return sum(share * n for share, n in told) / ticks if ticks else math.nan


def failure_class(run: dict[str, Any]) -> str:
    """A failed run's post-mortem class (trees/tools/postmortem.py); its reason if it has none."""
    failure = run.get("failure")
    return str(failure["class"]) if failure else str(run["reason"])


def failure_seeds(runs: list[dict[str, Any]]) -> dict[str, list[str]]:
    """The failed runs' arenas under each post-mortem class, most frequent class first."""
    by_class: dict[str, list[str]] = {}
    for r in runs:
        if not r["success"]:
            by_class.setdefault(failure_class(r), []).append(r["scenario"])
    return dict(sorted(by_class.items(), key=lambda kv: -len(kv[1])))


def stage_means(runs: list[dict[str, Any]], key: str = "stages_s") -> dict[str, float]:
    """Mean seconds per mission in each stage (STAGES' order, then any other), over ``runs``.

    ``key``: ``stages_s``, the seconds each stage ran, or ``stage_bounds_s``, each one's
    bound's share (its motion at the fastest pace: ``sim.oracle.kinematic_s``).
    """
    seen = {k for r in runs for k in r.get("stages_s", {})}
    names = [k for k in STAGES if k in seen] + sorted(seen - set(STAGES))
    return {k: statistics.fmean(r.get(key, {}).get(k, 0.0) for r in runs)
            for k in names} if runs else {}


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


def table(runs_by_planner: dict[str, list[dict[str, Any]]]) -> str:
    """The printed table of the runs, one column per planner."""
    cols = list(runs_by_planner)
    rows = [("runs", lambda s: f"{s['runs']}"),
            ("success", lambda s: f"{100 * s['success_rate']:.1f} % "
                                  f"[{100 * s['success_ci95'][0]:.1f}, "
                                  f"{100 * s['success_ci95'][1]:.1f}]"),
            ("mean time, successes", lambda s: f"{s['mean_success_s']:.1f} s"),
            ("mean time, all runs", lambda s: f"{s['mean_s']:.1f} s"),
            ("median time", lambda s: f"{s['median_s']:.1f} s"),
            ("p90 time", lambda s: f"{s['p90_s']:.1f} s"),
            ("time / honest bound", lambda s: f"{s['mean_over_bound']:.2f}"),
            ("red touched", lambda s: f"{s['red_touched']}"),
            ("red collected", lambda s: f"{s['red_collected']}"),
            ("wall hits", lambda s: f"{s['wall_hits']}"),
            ("time limit, standing still > 5 s", lambda s: f"{s['stuck_at_limit']}"),
            ("pose inside its 2σ ellipse, ticks", lambda s: f"{100 * s['pose_in_2sigma']:.1f} %")]
    table_stats = {c: stats(runs_by_planner[c]) for c in cols}
    lines = ["| " + " | ".join(["", *cols]) + " |", "|" + "---|" * (len(cols) + 1)]
    for name, fmt in rows:
        lines.append("| " + " | ".join([name, *(fmt(table_stats[c]) for c in cols)]) + " |")
    if "optimal" in table_stats and "greedy" in table_stats:
        lines.append(f"| mean time optimal ÷ greedy | "
                     f"{table_stats['optimal']['mean_s'] / table_stats['greedy']['mean_s']:.3f} |" +
                     " |" * (len(cols) - 1))
        runs = runs_by_planner["optimal"]
        best = statistics.fmean(r["bound_s"] for r in runs)
        nearest = statistics.fmean(r["bound_nearest_first_s"] for r in runs)
        lines.append(f"| honest bound, best order ÷ nearest first | {best / nearest:.3f} |" +
                     " |" * (len(cols) - 1))
    for stage in dict.fromkeys(k for c in cols for k in table_stats[c]["stages_s"]):
        lines.append(f"| s per mission: {stage} | " + " | ".join(
            f"{table_stats[c]['stages_s'].get(stage, 0.0):.2f}" for c in cols) + " |")
    lines += ["", *stage_table(table_stats[cols[0]], cols[0])]
    for c in cols:
        seeds = table_stats[c]["failure_seeds"]
        if not seeds:
            continue
        lines += ["", f"| why it failed ({c}) | runs | arenas |", "|---|---|---|"]
        for kind, names in seeds.items():
            shown = ", ".join(n.removeprefix("seed-") for n in names[:12])
            more = f" (+{len(names) - 12} more)" if len(names) > 12 else ""
            lines.append(f"| {kind} | {len(names)} | {shown}{more} |")
        lines.append(f"| every failure | {sum(len(n) for n in seeds.values())} | |")
    return "\n".join(lines) + "\n"


def stage_table(s: dict[str, Any], planner: str) -> list[str]:
    """Each stage's seconds per successful mission beside its bound's share, as table lines.

    The bound's share is the stage's true motion at the fastest pace (driven, turned and
    pushed: ``sim.oracle.kinematic_s``); the shares add up to at least the honest bound, as
    the path driven is no shorter than the bound's.
    """
    spent, share = s["success_stages_s"], s["success_bounds_s"]
    lines = [f"| stage ({planner}, successes) | s per mission | bound's share, s | × share |",
             "|---|---|---|---|"]
    for stage, sec in spent.items():
        part = share.get(stage, 0.0)
        ratio = f"{sec / part:.1f}" if part >= 0.01 else "—"
        lines.append(f"| {stage} | {sec:.2f} | {part:.2f} | {ratio} |")
    total, parts, bound = sum(spent.values()), sum(share.values()), s["mean_success_bound_s"]
    lines.append(f"| every stage | {total:.2f} | {parts:.2f} | "
                 f"{total / parts if parts else math.nan:.1f} |")
    lines.append(f"| the honest bound | | {bound:.2f} | {total / bound:.2f} |")
    return lines


def histogram(runs_by_planner: dict[str, list[dict[str, Any]]], path: Path) -> None:
    """Simulated mission times per planner, as bars side by side."""
    colours = {"optimal": (200, 120, 30), "greedy": (60, 160, 230)}
    times = [r["time_s"] for runs in runs_by_planner.values() for r in runs]
    lo, hi = 0.0, max(times) * 1.05
    bins = 24
    w, h, m = 900, 420, 60
    img = np.full((h, w, 3), 255, np.uint8)
    counts = {p: np.histogram([r["time_s"] for r in runs], bins=bins, range=(lo, hi))[0]
              for p, runs in runs_by_planner.items()}
    top = max(int(c.max()) for c in counts.values()) or 1
    bw = (w - 2 * m) / bins
    for k, (p, c) in enumerate(counts.items()):
        for i, n in enumerate(c):
            x0 = int(m + i * bw + k * bw / len(counts))
            x1 = int(x0 + bw / len(counts) - 1)
            y0 = int(h - m - (h - 2 * m) * n / top)
            cv2.rectangle(img, (x0, y0), (x1, h - m), colours.get(p, (120, 120, 120)), -1)
        cv2.putText(img, p, (w - m - 120, m + 20 * k), cv2.FONT_HERSHEY_SIMPLEX, 0.55,
                    colours.get(p, (120, 120, 120)), 2, cv2.LINE_AA)
    cv2.line(img, (m, h - m), (w - m, h - m), (0, 0, 0), 1)
    for i in range(0, bins + 1, 4):
        x = int(m + i * bw)
        cv2.putText(img, f"{lo + (hi - lo) * i / bins:.0f}", (x - 8, h - m + 20),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, "simulated mission time, s (runs per bin)", (m, h - 15),
                cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, f"max {top}", (5, m), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1,
                cv2.LINE_AA)
    cv2.imwrite(str(path), img)


STAGE_COLOURS = {"survey": (180, 180, 180), "rough turns": (60, 160, 230),
                 "approach": (200, 120, 30), "push": (120, 60, 10), "dodge": (40, 40, 200),
                 "home": (60, 170, 60), "squaring up": (30, 110, 30),
                 "release": (160, 60, 160), "search": (40, 200, 220),
                 "stopped": (0, 0, 0), "other": (220, 220, 220)}  # BGR


def stage_bars(bars: dict[str, dict[str, float]], path: Path,
               title: str = "seconds per mission, by stage") -> None:
    """One stacked bar per label: where a mission's mean seconds went, stage by stage."""
    w, m, row, legend = 900, 150, 46, 26
    h = 60 + row * len(bars) + legend * 2 + 30
    img = np.full((h, w, 3), 255, np.uint8)
    top = max((sum(b.values()) for b in bars.values()), default=1.0) or 1.0
    scale = (w - m - 75) / top  # room for the total after the longest bar
    font = cv2.FONT_HERSHEY_SIMPLEX
    cv2.putText(img, title, (10, 25), font, 0.6, (0, 0, 0), 1, cv2.LINE_AA)
    for k, (label, stages) in enumerate(bars.items()):
        y0, x = 45 + row * k, float(m)
        cv2.putText(img, label[:18], (10, y0 + 24), font, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
        for stage, sec in stages.items():
            x1 = x + sec * scale
            cv2.rectangle(img, (int(x), y0), (int(x1), y0 + row - 10),
                          STAGE_COLOURS.get(stage, (120, 120, 120)), -1)
            if x1 - x > 34:
                cv2.putText(img, f"{sec:.1f}", (int(x) + 3, y0 + 23), font, 0.42,
                            (255, 255, 255), 1, cv2.LINE_AA)
            x = x1
        cv2.putText(img, f"{sum(stages.values()):.1f} s", (int(x) + 5, y0 + 23), font, 0.45,
                    (0, 0, 0), 1, cv2.LINE_AA)
    names = list(dict.fromkeys(s for b in bars.values() for s in b))
    for i, stage in enumerate(names):
        x, y = 10 + (i % 5) * 175, h - 2 * legend - 10 + (i // 5) * legend
        cv2.rectangle(img, (x, y), (x + 16, y + 16), STAGE_COLOURS.get(stage, (120, 120, 120)),
                      -1)
        cv2.putText(img, stage, (x + 22, y + 14), font, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.imwrite(str(path), img)


def stage_bound_bars(s: dict[str, Any], path: Path,
                     title: str = "seconds per successful mission: the bound's share, "
                                  "and above it") -> None:
    """Each stage's bar: its bound's share (full colour) and each second above it (pale).

    A last bar puts the mission's time over the honest bound, so a person sees at a glance
    which stage holds the seconds above the bound.
    """
    spent, share = s["success_stages_s"], s["success_bounds_s"]
    rows = [*((k, v, share.get(k, 0.0), STAGE_COLOURS.get(k, (120, 120, 120)))
              for k, v in spent.items()),
            ("whole mission", sum(spent.values()), s["mean_success_bound_s"], (80, 80, 80))]
    w, m, row = 900, 130, 30
    img = np.full((60 + row * len(rows) + 40, w, 3), 255, np.uint8)
    top = max((v for _, v, _, _ in rows if v == v), default=1.0) or 1.0
    scale = (w - m - 200) / top
    font = cv2.FONT_HERSHEY_SIMPLEX
    cv2.putText(img, title, (10, 25), font, 0.55, (0, 0, 0), 1, cv2.LINE_AA)
    for k, (name, sec, part, colour) in enumerate(rows):
        y0 = 45 + row * k + (12 if name == "whole mission" else 0)
        pale = tuple(int(255 - (255 - c) * 0.3) for c in colour)
        x_part, x_end = m + int(min(part, sec) * scale), m + int(sec * scale)
        cv2.rectangle(img, (m, y0), (max(m, x_end), y0 + row - 8), pale, -1)
        cv2.rectangle(img, (m, y0), (max(m, x_part), y0 + row - 8), colour, -1)
        cv2.rectangle(img, (m, y0), (max(m, x_end), y0 + row - 8), colour, 1)
        cv2.putText(img, name, (10, y0 + 16), font, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
        ratio = f", {sec / part:.1f}x" if part >= 0.01 else ""
        cv2.putText(img, f"{sec:.2f} s (bound {part:.2f} s{ratio})", (x_end + 6, y0 + 16),
                    font, 0.42, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, "full colour: the bound's share (the stage's motion at the fastest pace);"
                " pale: the seconds above it", (10, img.shape[0] - 12), font, 0.42,
                (0, 0, 0), 1, cv2.LINE_AA)
    cv2.imwrite(str(path), img)


def tile(pictures: list[np.ndarray], columns: int = 2, width: int = 600) -> np.ndarray | None:
    """Pictures of any sizes as one grid (None for no picture).

    Each is scaled to ``width`` and padded white to its row's tallest; the last row is
    filled with white.
    """
    scaled = [cv2.resize(t, (width, max(1, round(width * t.shape[0] / t.shape[1]))))
              for t in pictures]
    if not scaled:
        return None
    rows = []
    for i in range(0, len(scaled), columns):
        row = scaled[i:i + columns]
        height = max(t.shape[0] for t in row)
        row += [np.full((height, width, 3), 255, np.uint8)] * (columns - len(row))
        rows.append(np.hstack([cv2.copyMakeBorder(t, 0, height - t.shape[0], 0, 0,
                                                  cv2.BORDER_CONSTANT, value=(255, 255, 255))
                               for t in row]))
    return np.vstack(rows)


def worst_grid(runs: list[dict[str, Any]], path: Path, count: int = 6) -> None:
    """The worst runs' trajectory pictures, failures first, then the slowest."""
    ranked = sorted((r for r in runs if r.get("picture")),
                    key=lambda r: (r["success"], -r["time_s"]))[:count]
    grid = tile([t for t in (cv2.imread(r["picture"]) for r in ranked) if t is not None])
    if grid is not None:
        cv2.imwrite(str(path), grid)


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


def write_pictures(runs_by_planner: dict[str, list[dict[str, Any]]], out: Path,
                   stream: TextIO = sys.stderr) -> list[Path]:
    """histogram.png, stages.png, bound.png and worst.png in ``out``; the ones written.

    A picture that fails costs one warning line on ``stream``, never the others or the
    figures (written first, by ``write_figures``).
    """
    every = [r for runs in runs_by_planner.values() for r in runs]
    drawings = {"histogram.png": lambda p: histogram(runs_by_planner, p),
                "stages.png": lambda p: stage_bars(
                    {k: stage_means(runs) for k, runs in runs_by_planner.items()}, p),
                "bound.png": lambda p: stage_bound_bars(stats(next(iter(
                    runs_by_planner.values()))), p),
                "worst.png": lambda p: worst_grid(every, p)}
    written = []
    for name, draw in drawings.items():
        try:
            draw(out / name)
        except Exception as exc:  # noqa: BLE001 - a picture never costs the bench its figures
            stream.write(f"bench: warning: {out / name} not drawn ({type(exc).__name__}: "
                         f"{exc})\n")
        else:
            written.append(out / name)
    return written
