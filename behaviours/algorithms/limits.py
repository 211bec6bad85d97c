"""The command nearest the one wanted that keeps every limit the command filters set.

Each filter says what it keeps the body off as limits on the (forward, left) command, a
half-plane each: ``normal · command ≤ bound`` (no speed toward a red ball or a wall, a cap on
the forward speed near a red ball, the push away from a wall the body is inside the margin
of). Taken one after another, a filter undoes another's work: taking out the motion toward
a wall turns what is left toward a red ball, and the push off a wall goes into one. Solved
together, the command is the one nearest the wanted command that keeps them all.

Hard limits always hold (each is kept by standing still); a soft one (the push away from a
wall) holds where the hard ones leave room for it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

Vector = tuple[float, float]

SLACK = 1e-9  # a limit kept to this, in command units


@dataclass(frozen=True)
class Limit:
    """``normal · (forward, left) ≤ bound``, set by the filter ``source``."""

    normal: Vector
    bound: float
    source: str
    hard: bool = True

    def holds(self, v: Vector, slack: float = SLACK) -> bool:
        """True when ``v`` keeps this limit."""
        return self.normal[0] * v[0] + self.normal[1] * v[1] <= self.bound + slack


def box(source: str, largest: float = 1.0) -> list[Limit]:
    """Each axis within ±``largest`` (full scale)."""
    return [Limit((1.0, 0.0), largest, source), Limit((-1.0, 0.0), largest, source),
            Limit((0.0, 1.0), largest, source), Limit((0.0, -1.0), largest, source)]


def nearest_within(v: Vector, limits: Sequence[Limit]) -> Vector:
    """The point nearest ``v`` that keeps every limit (a small quadratic programme in 2-D).

    The nearest point of a polygon is ``v`` itself, its projection onto one edge's line, or a
    corner where two lines meet: every such candidate that keeps all the limits is tried.
    ``limits`` must leave some point (the hard ones leave the origin).
    """
    if all(lim.holds(v) for lim in limits):
        return v
    candidates = [_onto(v, lim) for lim in limits if not lim.holds(v)]
    for a, b in itertools.combinations(limits, 2):
        corner = _corner(a, b)
        if corner is not None:
            candidates.append(corner)
    inside = [c for c in candidates if all(lim.holds(c, 1e-7) for lim in limits)]
    if not inside:
        raise ValueError("the limits leave no command")
    return min(inside, key=lambda c: math.hypot(c[0] - v[0], c[1] - v[1]))


def allowed(v: Vector, limits: Sequence[Limit]) -> tuple[Vector, list[str]]:
    """The command kept within the hard limits, and the soft ones where room is left.

    Returns it and the sources whose limits the wanted ``v`` broke (each source once, in
    the order of ``limits``).
    """
    broken = list(dict.fromkeys(lim.source for lim in limits if not lim.holds(v)))
    hard = [lim for lim in limits if lim.hard]
    try:
        return nearest_within(v, limits), broken
    except ValueError:  # the soft limits cannot all hold with the hard ones
        return nearest_within(v, hard), broken


def _onto(v: Vector, lim: Limit) -> Vector:
    """``v`` moved straight onto ``lim``'s line."""
    n, length2 = lim.normal, lim.normal[0] ** 2 + lim.normal[1] ** 2
    over = (n[0] * v[0] + n[1] * v[1] - lim.bound) / length2
    return (v[0] - over * n[0], v[1] - over * n[1])


def _corner(a: Limit, b: Limit) -> Vector | None:
    """Where the lines of ``a`` and ``b`` meet (None: parallel)."""
    det = a.normal[0] * b.normal[1] - a.normal[1] * b.normal[0]
    if abs(det) < 1e-12:
        return None
    return ((a.bound * b.normal[1] - b.bound * a.normal[1]) / det,
            (a.normal[0] * b.bound - b.normal[0] * a.bound) / det)
