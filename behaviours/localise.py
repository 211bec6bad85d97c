"""Localise: the pose from dead reckoning between sightings, corrected by what is seen.

The drive calibration is never quite right (battery, floor, wheels), so the pose that the
commands imply drifts. Landmarks stand still at known places: the two green balls of the
basket (arena settings) and every ball of the survey, taken from the known start pose (red
balls are never touched; blue ones until taken in). Each new frame, the balls seen are
matched to landmarks of their colour near where the pose puts them; the pose that best
explains the matches (a weighted 2-D fit: heading and position from two or more spread
landmarks, position alone from one) pulls the estimate part of the way toward it.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from behaviours.base import MissionBehaviour
from behaviours.blackboard import CLOCK, LANDMARKS, POSE, POSE_FIX, SENT, SURVEY
from behaviours.config import ArenaSettings, DriveCalibration, LocaliseSettings
from perception.geometry import from_frame, wrap

Landmark = tuple[str, float, float]  # colour, world x, world y (m)
Pair = tuple[tuple[float, float], tuple[float, float], float]  # seen (robot), landmark, weight


def fit_pose(pairs: list[tuple[tuple[float, float], tuple[float, float], float]],
             yaw: float, min_spread_m: float) -> tuple[float, float, float]:
    """The world pose (x, y, yaw) that carries robot-frame points onto their world
    landmarks, weighted: ``pairs`` of (robot point, world point, weight). With landmarks
    closer together than ``min_spread_m`` the heading stays ``yaw``."""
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
    c, s = math.cos(yaw), math.sin(yaw)
    return (qbar[0] - (c * pbar[0] - s * pbar[1]), qbar[1] - (s * pbar[0] + c * pbar[1]), yaw)


class Localise(MissionBehaviour):
    """Always SUCCESS; writes ``/mission/pose`` and, once the survey is in, the landmarks."""

    reads = (SENT, POSE, SURVEY, LANDMARKS, POSE_FIX)
    writes = (POSE, LANDMARKS, POSE_FIX)

    def __init__(self, s: LocaliseSettings, a: ArenaSettings, drive: DriveCalibration,
                 name: str = "Localise") -> None:
        super().__init__(name)
        self.s, self.a, self.cal = s, a, drive
        self.last: float | None = None
        self.last_frame: int | None = None

    def start(self) -> tuple[float, float, float]:
        a = self.a
        return (a.start_x_m, a.start_y_m, math.radians(a.start_yaw_deg))

    def landmarks(self) -> tuple[Landmark, ...]:
        marks = self.bb.get(LANDMARKS)
        survey = self.bb.get(SURVEY)
        if not marks and survey is not None:
            start = self.start()
            a = self.a
            marks = tuple((colour, *from_frame(b.xy, start[:2], start[2]))
                          for colour in ("blue", "red") for b in getattr(survey, colour)) + (
                ("green", a.green_x_m, a.green_half_spacing_m),
                ("green", a.green_x_m, -a.green_half_spacing_m))
            self.bb.set(LANDMARKS, marks)
        return marks or (("green", self.a.green_x_m, self.a.green_half_spacing_m),
                         ("green", self.a.green_x_m, -self.a.green_half_spacing_m))

    def update(self) -> Status:
        now = self.bb.get(CLOCK)
        x, y, yaw = self.bb.get(POSE) or self.start()
        dt = 0.0 if self.last is None else now - self.last
        self.last = now
        cmd = self.bb.get(SENT)
        dx, dy, dyaw = self.cal.motion(cmd.forward, cmd.left, cmd.turn, dt)
        c, s = math.cos(yaw + dyaw / 2), math.sin(yaw + dyaw / 2)  # at mid-turn
        pose = (x + c * dx - s * dy, y + s * dx + c * dy, yaw + dyaw)
        obs = self.obs
        if obs is not None and obs.frame != self.last_frame:
            self.last_frame = obs.frame
            pose = self.correct(pose, obs, now)
        self.bb.set(POSE, pose)
        return Status.SUCCESS

    def correct(self, pose: tuple[float, float, float], obs: object,
                now: float) -> tuple[float, float, float]:
        """Match, then keep the largest set of matches that agree on one shift of the pose
        (a false blob, a pushed ball or a wrong match does not), and fit to those."""
        s, marks = self.s, self.landmarks()
        pairs: list[Pair] = []
        for colour in ("blue", "red", "green"):
            for b in getattr(obs, colour):
                if b.range > s.max_range_m:
                    continue
                wx, wy = from_frame(b.xy, pose[:2], pose[2])
                near = min((m for m in marks if m[0] == colour),
                           key=lambda m: math.hypot(m[1] - wx, m[2] - wy), default=None)
                if near is None:
                    continue
                gate = s.gate_m + s.gate_per_m * b.range
                if math.hypot(near[1] - wx, near[2] - wy) <= gate:
                    sigma = s.sigma_m + s.sigma_per_m2 * b.range * b.range
                    pairs.append((b.xy, (near[1], near[2]), 1.0 / (sigma * sigma)))
        inliers = self.agreeing(pairs, pose)
        if len(inliers) < s.min_matches:
            return pose
        fx, fy, fyaw = fit_pose(inliers, pose[2], s.min_spread_m)
        k = s.gain
        self.bb.set(POSE_FIX, (now, len(inliers)))
        return (pose[0] + k * (fx - pose[0]), pose[1] + k * (fy - pose[1]),
                pose[2] + k * wrap(fyaw - pose[2]))

    def agreeing(self, pairs: list[Pair], pose: tuple[float, float, float]) -> list[Pair]:
        """The largest subset of ``pairs`` whose shifts (landmark minus where the pose puts
        the ball) agree within ``agree_m`` of one of them."""
        def shift(pair: Pair) -> tuple[float, float]:
            wx, wy = from_frame(pair[0], pose[:2], pose[2])
            return (pair[1][0] - wx, pair[1][1] - wy)
        shifts = [shift(p) for p in pairs]
        best: list[Pair] = []
        for a in shifts:
            agree = [p for p, b in zip(pairs, shifts, strict=True)
                     if math.dist(a, b) <= self.s.agree_m]
            if len(agree) > len(best):
                best = agree
        return best
