"""The pure parts of localisation: the weighted pose fit and the drive-gain learner.

Functions of their inputs: Localise (behaviours.localise) calls them every frame.
"""

from __future__ import annotations

import math

from corral.behaviours.settings import LocaliseSettings
from corral.perception.geometry import Point, Pose2, rotate, wrap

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


class GainLearner:
    """How the drive really moves against its calibration, learned from pairs of good fixes.

    How the drive really moves against its calibration, from pairs of good fixes: the
    turn the fixes show against the turn the commands imply and the time spent moving (a
    turn gain and a yaw drift while moving: least squares over all such windows), and the
    displacement they show against the forward and sideways displacements the commands
    imply; older windows weigh less.
    """

    def __init__(self, localise: LocaliseSettings) -> None:
        self.localise = localise
        self.gains = (1.0, 1.0, 1.0)
        self.drift = 0.0  # rad/s of turn while moving, on top of the turn commanded
        self.odo_turn = 0.0  # since the last good fix, at calibration (gain 1)
        self.odo_time = 0.0  # ... seconds of motion commanded
        self.odo_fwd = [0.0, 0.0]  # world displacement from forward commands, gain 1
        self.odo_lat = [0.0, 0.0]  # ... from sideways commands
        self.turn_fix: float | None = None  # the heading the turn window started from
        self.move_fix: tuple[float, float] | None = None  # ... the place the travel window
        self.turn_sums = [0.0, 0.0, 0.0, 0.0, 0.0]  # Σoo, Σot, Σtt, Σo·seen, Σt·seen
        self.move_sums = [0.0, 0.0, 0.0, 0.0, 0.0]  # Σff, Σfl, Σll, Σf·D, Σl·D

    def step(self, dx: float, dy: float, dyaw: float, yaw: float, moving_s: float) -> None:
        """Adds one odometry step at gain 1 to the open windows.

        Odometry at gain 1 (dx, dy along the body, dyaw), the body at world ``yaw``,
        over ``moving_s`` seconds of commanded motion.
        """
        cos, sin = math.cos(yaw), math.sin(yaw)
        self.odo_turn += dyaw
        self.odo_time += moving_s
        self.odo_fwd[0] += cos * dx
        self.odo_fwd[1] += sin * dx
        self.odo_lat[0] -= sin * dy
        self.odo_lat[1] += cos * dy

    def learn_turn(self, heading: float) -> None:
        """Closes the turn window: fits the turn gain and the yaw drift to every window so far.

        Close the turn window at a good fix's ``heading``: fit the turn gain and the
        drift to every window so far (either alone while the other is not yet seen). A
        window that no turn gain within the limits, or drift within its limit, explains is
        left out: a wrong fix, or a turn held by a wall.
        """
        localise = self.localise
        lo, hi = min(localise.gain_limits), max(localise.gain_limits)
        o, t, gt = self.odo_turn, self.odo_time, self.gains[2]
        told = gt * o + self.drift * t
        seen = told + wrap(heading - self.turn_fix - told)  # type: ignore[operator]
        limit = math.radians(localise.drift_limit_deg_s)
        if abs(o) >= math.radians(localise.learn_min_turn_deg) and \
                not lo <= (seen - self.drift * t) / o <= hi or \
                abs(o) < math.radians(localise.learn_min_turn_deg) and t > 0 and \
                abs(seen - gt * o) / t > limit:
            return  # a window no drive within the limits explains: a wrong fix, a stall
        m = [localise.learn_memory * a + b for a, b in zip(
            self.turn_sums, (o * o, o * t, t * t, o * seen, t * seen), strict=True)]
        self.turn_sums = m
        turned = m[0] >= math.radians(localise.learn_min_turn_deg) ** 2
        moved = m[2] >= localise.learn_drift_s ** 2
        det = m[0] * m[2] - m[1] * m[1]
        if turned and moved and det > 0.2 * m[0] * m[2]:  # both, told apart
            gt, self.drift = (m[3] * m[2] - m[4] * m[1]) / det, (m[4] * m[0] - m[3] * m[1]) / det
        elif turned:
            gt = (m[3] - self.drift * m[1]) / m[0]
        elif moved:
            self.drift = (m[4] - gt * m[1]) / m[2]
        self.drift = max(-limit, min(limit, self.drift))
        self.gains = (self.gains[0], self.gains[1], min(hi, max(lo, gt)))

    def learn_travel(self, d: tuple[float, float]) -> None:
        """Closes the travel window: fits the forward and lateral gains to every window so far.

        ``d`` is the displacement the fixes show. The forward gain is fitted alone while
        there has been too little sideways motion. A window whose displacement no gain
        within the limits explains (a push against a wall) is left out.
        """
        localise = self.localise
        lo, hi = min(localise.gain_limits), max(localise.gain_limits)
        f, lat = self.odo_fwd, self.odo_lat
        told = math.hypot(f[0] + lat[0], f[1] + lat[1])  # at gain 1
        if told == 0 or not lo <= math.hypot(*d) / told <= hi:
            return
        new = (f[0] * f[0] + f[1] * f[1], f[0] * lat[0] + f[1] * lat[1],
               lat[0] * lat[0] + lat[1] * lat[1], f[0] * d[0] + f[1] * d[1],
               lat[0] * d[0] + lat[1] * d[1])
        m = [localise.learn_memory * a + b for a, b in zip(self.move_sums, new, strict=True)]
        self.move_sums = m
        gf, gl, gt = self.gains
        det = m[0] * m[2] - m[1] * m[1]
        if m[0] > 0.25 and m[2] > 0.25 and abs(det) > 1e-6:
            gf = (m[3] * m[2] - m[4] * m[1]) / det
            gl = (m[4] * m[0] - m[3] * m[1]) / det
        elif m[0] > 0.25:  # too little sideways motion yet: forward alone
            gf = (m[3] - gl * m[1]) / m[0]
        self.gains = (min(hi, max(lo, gf)), min(hi, max(lo, gl)), gt)

    def good_fix(self, pose: Pose2) -> None:
        """A fix that also fixed the heading.

        Once the turn, the time moving or the travel since the fix the window started from
        is large enough, learn from that window and start the next.
        """
        localise = self.localise
        if self.turn_fix is None or \
                abs(self.odo_turn) >= math.radians(localise.learn_min_turn_deg) \
                or self.odo_time >= localise.learn_drift_s:
            if self.turn_fix is not None:
                self.learn_turn(pose[2])
            self.turn_fix, self.odo_turn, self.odo_time = pose[2], 0.0, 0.0
        f, lat = self.odo_fwd, self.odo_lat
        travel = math.hypot(*f) + math.hypot(*lat)
        if self.move_fix is None or travel >= localise.learn_min_travel_m:
            if self.move_fix is not None:
                self.learn_travel((pose[0] - self.move_fix[0], pose[1] - self.move_fix[1]))
            self.move_fix, self.odo_fwd, self.odo_lat = pose[:2], [0.0, 0.0], [0.0, 0.0]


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

