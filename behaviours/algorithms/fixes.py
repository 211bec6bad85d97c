"""The pure parts of localisation: the weighted pose fit and the basket's pair of green balls.

Functions of their inputs: Localise (behaviours.localise) calls them every frame.
"""

from __future__ import annotations

import math

from corral.perception.geometry import Point, Pose2, rotate

Landmark = tuple[str, float, float]  # colour, world x, world y (m)
Pair = tuple[tuple[float, float], tuple[float, float], float]  # seen (robot), landmark, weight


def fit_pose(pairs: list[Pair], yaw: float, min_spread_m: float) -> Pose2:
    """The world pose that carries robot-frame points onto their landmarks, weighted.

    The world pose (x, y, yaw) that carries robot-frame points onto their world
    landmarks, weighted: ``pairs`` of (robot point, world point, weight). With landmarks
    closer together than ``min_spread_m`` the heading stays ``yaw``.
    """
    total = sum(w for _, _, w in pairs)
    pbar = (sum(p[0] * w for p, _, w in pairs) / total, sum(p[1] * w for p, _, w in pairs) / total)
    qbar = (sum(q[0] * w for _, q, w in pairs) / total, sum(q[1] * w for _, q, w in pairs) / total)
    spread = max(math.dist(a, b) for (_, a, _), (_, b, _) in zip(pairs, pairs[1:], strict=False)) \
        if len(pairs) > 1 else 0.0
    if spread >= min_spread_m:
        num = sum(w * ((p[0] - pbar[0]) * (q[1] - qbar[1]) - (p[1] - pbar[1]) * (q[0] - qbar[0]))
                  for p, q, w in pairs)
        den = sum(w * ((p[0] - pbar[0]) * (q[0] - qbar[0]) + (p[1] - pbar[1]) * (q[1] - qbar[1]))
                  for p, q, w in pairs)
        yaw = math.atan2(num, den)
    turned = rotate(pbar, yaw)
    return Pose2(qbar[0] - turned[0], qbar[1] - turned[1], yaw)


def spread(pairs: list[Pair]) -> float:
    """How far apart the farthest two landmarks of ``pairs`` are, m."""
    return max(math.dist(p[1], q[1]) for p in pairs for q in pairs)


def basket_pairs(greens: list[Point], green_x_m: float, half_spacing_m: float,
                 tolerance_m: float) -> list[Pair]:
    """Two green balls seen at the basket's spacing, each paired with its world place.

    ``greens`` are robot-frame points. Two green balls at their known spacing are the
    basket's, whatever the drift. They stand against the basket wall, so a camera that sees
    them faces that wall: the one on the robot's left is the one at world -y. Empty unless
    exactly two are given and their spacing fits within ``tolerance_m``.
    """
    if len(greens) != 2:
        return []
    one, other = greens
    if abs(math.dist(one, other) - 2 * half_spacing_m) > tolerance_m:
        return []
    left, right = (one, other) if one[1] > other[1] else (other, one)
    return [(left, (green_x_m, -half_spacing_m), 1.0), (right, (green_x_m, half_spacing_m), 1.0)]

