"""Paired comparisons of two benches on the same arenas: flips, McNemar's exact test, times.

Two versions run on the same arenas and world give pairs of runs. Only the discordant pairs
(one version succeeded where the other failed) carry evidence of a change in success;
McNemar's exact test asks how likely that many flips one way are if the change did nothing
(a two-sided binomial test with p = 1/2 on the discordant pairs). The time difference is
measured on the arenas both versions finished, pair by pair, with its 95 % interval.
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass
from typing import Any

from corral.trees.tools.bench_stats import failure_class


def mcnemar_exact(broken: int, fixed: int) -> float:
    """Two-sided exact McNemar p-value for ``broken`` and ``fixed`` discordant pairs."""
    n = broken + fixed
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, k) for k in range(min(broken, fixed) + 1)) / 2 ** n
    return min(1.0, 2 * tail)


def t_quantile(p: float, df: int) -> float:
    """Student's t quantile: exact for 1 and 2 degrees of freedom, else Cornish-Fisher.

    The expansion is within 0.004 of the table at 3 degrees of freedom and closer above.
    """
    if df <= 0:
        return math.inf
    if df == 1:
        return math.tan(math.pi * (p - 0.5))
    if df == 2:
        return (2 * p - 1) / math.sqrt(2 * p * (1 - p))
    z = statistics.NormalDist().inv_cdf(p)
    terms = (z ** 3 + z) / 4, (5 * z ** 5 + 16 * z ** 3 + 3 * z) / 96, \
        (3 * z ** 7 + 19 * z ** 5 + 17 * z ** 3 - 15 * z) / 384, \
        (79 * z ** 9 + 776 * z ** 7 + 1482 * z ** 5 - 1920 * z ** 3 - 945 * z) / 92160
    return z + sum(t / df ** (k + 1) for k, t in enumerate(terms))


@dataclass(frozen=True)
class PairedDifference:
    """The mean of after − before over the pairs, with its 95 % interval."""

    pairs: int
    mean: float
    low: float
    high: float


def paired_difference(before: list[float], after: list[float]) -> PairedDifference:
    """Pair by pair, after minus before: the mean and its 95 % t interval (nan: < 2 pairs)."""
    diffs = [a - b for a, b in zip(after, before, strict=True)]
    if len(diffs) < 2:
        mean = diffs[0] if diffs else math.nan
        return PairedDifference(len(diffs), mean, math.nan, math.nan)
    mean = statistics.fmean(diffs)
    half = t_quantile(0.975, len(diffs) - 1) * statistics.stdev(diffs) / math.sqrt(len(diffs))
    return PairedDifference(len(diffs), mean, mean - half, mean + half)


@dataclass(frozen=True)
class Comparison:
    """Two benches of the same arenas, paired."""

    pairs: int
    fixed: list[tuple[str, str]]  # (arena, the class it failed with before)
    broken: list[tuple[str, str]]  # (arena, the class it fails with now)
    p_value: float
    time: PairedDifference  # seconds, on the arenas both succeeded
    before_success: int
    after_success: int


def compare(before: list[dict[str, Any]], after: list[dict[str, Any]]) -> Comparison:
    """Pairs the runs by arena (their scenario name) and compares them."""
    old = {r["scenario"]: r for r in before}
    pairs = [(old[r["scenario"]], r) for r in after if r["scenario"] in old]
    fixed = [(a["scenario"], failure_class(b)) for b, a in pairs
             if a["success"] and not b["success"]]
    broken = [(a["scenario"], failure_class(a)) for b, a in pairs
              if b["success"] and not a["success"]]
    both = [(b["time_s"], a["time_s"]) for b, a in pairs if a["success"] and b["success"]]
    return Comparison(len(pairs), fixed, broken, mcnemar_exact(len(broken), len(fixed)),
                      paired_difference([b for b, _ in both], [a for _, a in both]),
                      sum(b["success"] for b, _ in pairs), sum(a["success"] for _, a in pairs))


def unlike_robots(before: list[dict[str, Any]], after: list[dict[str, Any]]) -> int:
    """How many pairs ran on two different robots (``robots_differ``)."""
    old = {r["scenario"]: r for r in before}
    return sum(1 for r in after if r["scenario"] in old and robots_differ(old[r["scenario"]], r))


def robots_differ(before: dict[str, Any], after: dict[str, Any]) -> bool:
    """Whether two runs' robots differ.

    Their drawn profiles differ, or, where both runs recorded it, ``robot``: the simulated
    robot's own settings (its speeds, body, response, camera noise).
    """
    if before.get("profile") != after.get("profile"):
        return True
    return "robot" in before and "robot" in after and before["robot"] != after["robot"]


def report(c: Comparison, label: str = "", unlike: int = 0) -> str:
    """The printed comparison: success each way, the flips with their classes, p, time.

    ``unlike``: pairs whose two runs had different robots (allowed by the caller); said first.
    """
    def listed(flips: list[tuple[str, str]]) -> str:
        return "; ".join(f"{name.removeprefix('seed-')} ({kind})" for name, kind in flips) \
            or "none"
    t = c.time
    lines = [f"paired comparison{f' ({label})' if label else ''} on {c.pairs} arenas:"]
    if unlike:
        lines.append(f"  NOT PAIRED LIKE WITH LIKE: {unlike} of {c.pairs} pairs ran on two "
                     "different robots (--allow-other-robots); a flip may be the robot's")
    lines += [
             f"  success before {c.before_success}, now {c.after_success} "
             f"({c.after_success - c.before_success:+d})",
             f"  fixed {len(c.fixed)}: {listed(c.fixed)}",
             f"  broken {len(c.broken)}: {listed(c.broken)}",
             f"  McNemar's exact p = {c.p_value:.4g} "
             f"({len(c.fixed)} fixed against {len(c.broken)} broken)",
             f"  time, now − before, on the {t.pairs} arenas both finished: {t.mean:+.3f} s "
             f"[{t.low:+.3f}, {t.high:+.3f}] (95 %)"]
    return "\n".join(lines) + "\n"
