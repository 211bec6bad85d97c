"""Scenario files: their validation, and a generator of random legal arenas.

Scenario files (the fixed YAML format of docs/contracts.md), their validation, and a generator of
random legal arenas that follows the field rules.
"""

from __future__ import annotations

import math
import os
import random
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from corral.config import key_name, read_yaml

BALL_RADIUS_M = 0.036
MIN_SPACING_M = 0.5       # field rule: between balls, and from the walls
MIN_FROM_START_M = 2.5    # field rule: every ball this far from the start
DEFAULT_START = (0.45, 0.0, 0.0)
DEFAULT_GREEN = ((0.05, 0.30), (0.05, -0.30))


class ScenarioError(ValueError):
    """A broken scenario file; the message is one line naming the problem."""


@dataclass(frozen=True)
class ScenarioBall:
    """One ball of a scenario: colour and world position, m."""
    color: str
    x: float
    y: float


@dataclass(frozen=True)
class Scenario:
    """An arena: size, start pose (world frame, yaw in radians), basket markers and balls."""

    name: str
    length: float
    width: float
    start: tuple[float, float, float]
    green: tuple[tuple[float, float], tuple[float, float]]
    balls: tuple[ScenarioBall, ...]
    seed: int

    def to_yaml(self) -> str:
        """The scenario in the fixed file format."""
        data = {
            "name": self.name, "arena": {"length_m": self.length, "width_m": self.width},
            "start": {"x_m": self.start[0], "y_m": self.start[1],
                      "yaw_deg": round(math.degrees(self.start[2]), 6)},
            "goal": {"green": [list(g) for g in self.green]},
            "balls": [{"color": b.color, "x_m": b.x, "y_m": b.y} for b in self.balls],
            "seed": self.seed,
        }
        return yaml.safe_dump(data, sort_keys=False)


def _num(where: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise ScenarioError(f"{where}: expected a number, got {value!r}")
    return float(value)


def _mapping(where: str, value: Any, keys: set[str]) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise ScenarioError(f"{where}: expected a mapping, got {value!r}")
    unknown = set(value) - keys
    if unknown:
        raise ScenarioError(f"{where}.{sorted(map(key_name, unknown))[0]}: unknown key "
                            f"(expected one of: "
                            f"{', '.join(sorted(keys))})")
    missing = keys - set(value)
    if missing:
        raise ScenarioError(f"{where}.{sorted(missing)[0]}: missing")
    return value


def parse(data: Any, origin: str) -> Scenario:
    """Check a scenario's structure and geometry; every problem is one ScenarioError line."""
    top = _mapping(origin, data, {"name", "arena", "start", "goal", "balls", "seed"})
    arena = _mapping(f"{origin}: arena", top["arena"], {"length_m", "width_m"})
    length, width = _num(f"{origin}: arena.length_m", arena["length_m"]), _num(
        f"{origin}: arena.width_m", arena["width_m"])
    if length <= 0 or width <= 0:
        raise ScenarioError(f"{origin}: arena: expected a positive size, got {length} × {width}")
    start_map = _mapping(f"{origin}: start", top["start"], {"x_m", "y_m", "yaw_deg"})
    start = (_num(f"{origin}: start.x_m", start_map["x_m"]),
             _num(f"{origin}: start.y_m", start_map["y_m"]),
             math.radians(_num(f"{origin}: start.yaw_deg", start_map["yaw_deg"])))
    goal = _mapping(f"{origin}: goal", top["goal"], {"green"})
    greens = goal["green"]
    if not isinstance(greens, list) or len(greens) != 2:
        raise ScenarioError(f"{origin}: goal.green: expected two green balls [[x, y], [x, y]], "
                            f"got {greens!r}")
    green = []
    for i, g in enumerate(greens):
        if not isinstance(g, list) or len(g) != 2:
            raise ScenarioError(f"{origin}: goal.green[{i}]: expected [x, y], got {g!r}")
        green.append((_num(f"{origin}: goal.green[{i}][0]", g[0]),
                      _num(f"{origin}: goal.green[{i}][1]", g[1])))
    if not isinstance(top["balls"], list):
        raise ScenarioError(f"{origin}: balls: expected a list, got {top['balls']!r}")
    balls = []
    for i, b in enumerate(top["balls"]):
        where = f"{origin}: balls[{i}]"
        b = _mapping(where, b, {"color", "x_m", "y_m"})
        if b["color"] not in ("blue", "red"):
            hint = " (green balls belong in goal.green)" if b["color"] == "green" else ""
            raise ScenarioError(f"{where}.color: expected blue or red, got {b['color']!r}{hint}")
        balls.append(ScenarioBall(b["color"], _num(f"{where}.x_m", b["x_m"]),
                                  _num(f"{where}.y_m", b["y_m"])))
    if not isinstance(top["name"], str) or not top["name"]:
        raise ScenarioError(f"{origin}: name: expected a non-empty string, got {top['name']!r}")
    if isinstance(top["seed"], bool) or not isinstance(top["seed"], int):
        raise ScenarioError(f"{origin}: seed: expected an integer, got {top['seed']!r}")
    sc = Scenario(top["name"], length, width, start, (green[0], green[1]), tuple(balls),
                  top["seed"])
    _check_geometry(sc, origin)
    return sc


def _check_geometry(sc: Scenario, origin: str) -> None:
    r = BALL_RADIUS_M
    points = [(f"balls[{i}]", b.x, b.y) for i, b in enumerate(sc.balls)]
    points += [(f"goal.green[{i}]", g[0], g[1]) for i, g in enumerate(sc.green)]
    for where, x, y in points:
        if not (r <= x <= sc.length - r and -sc.width / 2 + r <= y <= sc.width / 2 - r):
            raise ScenarioError(f"{origin}: {where}: ({x}, {y}) is outside the "
                                f"{sc.length} × {sc.width} m arena")
    for i, (wa, xa, ya) in enumerate(points):
        for wb, xb, yb in points[i + 1:]:
            if math.hypot(xa - xb, ya - yb) < 2 * r:
                raise ScenarioError(f"{origin}: {wa} and {wb} overlap")
    x, y, _ = sc.start
    if not (0 < x < sc.length and -sc.width / 2 < y < sc.width / 2):
        raise ScenarioError(f"{origin}: start: ({x}, {y}) is outside the arena")
    if not any(b.color == "blue" for b in sc.balls):
        raise ScenarioError(f"{origin}: balls: expected at least one blue ball")


def load_scenario(path: str | Path) -> Scenario:
    """The scenario in ``path``, or a one-line error naming the file and key."""
    path = Path(path)
    return parse(read_yaml(path, ScenarioError), str(path))


TUNING_BLOCKS = (range(0, 1000), range(10000, 20000))
"""Tuning arenas: tests, tuning, choosing between versions by paired runs."""
TUNING_SEEDS = TUNING_BLOCKS[0]  # the first block, where benches and tests start
# Evaluation arenas come in blocks of 200, each run for one round of reported figures only,
# then spent: 1000-1999 (every block spent), then 4000-5999 (4000, 4200, ... in that order).
EVALUATION_SEEDS = (range(1000, 2000), range(4000, 6000))
EVALUATION_BLOCKS = tuple(range(start, start + 200) for start in range(4000, 6000, 200))
TUNING_ONLY = "CORRAL_TUNING_ONLY"  # set (the test suite sets it): evaluation arenas refused


def is_tuning_seed(seed: int) -> bool:
    """Whether ``seed`` is a tuning arena (0-999 or 10000-19999)."""
    return any(seed in seeds for seeds in TUNING_BLOCKS)


def is_evaluation_seed(seed: int) -> bool:
    """Whether ``seed`` is an evaluation arena (spent or not), never for tests or tuning."""
    return any(seed in seeds for seeds in EVALUATION_SEEDS)


def generate(seed: int, blue: int = 3, red: int = 3) -> Scenario:
    """A random legal arena (the field rules of docs/contracts.md) that depends only on ``seed``."""
    if is_evaluation_seed(seed) and os.environ.get(TUNING_ONLY):
        raise ScenarioError(f"seed {seed}: an evaluation arena (1000-1999 and 4000-5999), and "
                            f"{TUNING_ONLY} is set: tests and tuning use seeds 0-999 and "
                            "10000-19999")
    rng = random.Random(seed)
    length, width = 5.0, 3.0
    start = DEFAULT_START
    for _ in range(10000):
        pts: list[tuple[float, float]] = []
        for _ in range(2000):
            p = (round(rng.uniform(MIN_SPACING_M, length - MIN_SPACING_M), 3),
                 round(rng.uniform(-width / 2 + MIN_SPACING_M, width / 2 - MIN_SPACING_M), 3))
            if math.dist(p, start[:2]) < MIN_FROM_START_M:
                continue
            if all(math.dist(p, q) >= MIN_SPACING_M for q in pts):
                pts.append(p)
                if len(pts) == blue + red:
                    break
        if len(pts) == blue + red:
            break
    else:  # pragma: no cover - the field leaves plenty of room
        raise RuntimeError(f"no legal arena found for seed {seed}")
    colors = ["blue"] * blue + ["red"] * red
    balls = tuple(ScenarioBall(c, x, y) for c, (x, y) in zip(colors, pts, strict=True))
    return Scenario(f"seed-{seed}", length, width, start, DEFAULT_GREEN, balls, seed)
