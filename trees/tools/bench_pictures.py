"""The bench's pictures: the time histogram, the stages, the bound's share, the worst runs.

Each is drawn from the runs' records with OpenCV; a picture that fails costs one warning
line (``write_pictures``), never the figures, which are written first.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any, TextIO

import cv2
import numpy as np

from corral.trees.tools.bench_stats import stage_means, stats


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
