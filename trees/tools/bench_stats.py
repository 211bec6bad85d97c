"""The bench's statistics: success with its interval, times, classes, stages, the tables.

Pure functions of the runs' records (``corral bench``'s runs.json), shared by the bench,
``tune`` and the benchmarks.
"""

from __future__ import annotations

import math
import statistics
from collections import Counter
from collections.abc import Sequence
from typing import Any

from corral.behaviours.base import STAGES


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
