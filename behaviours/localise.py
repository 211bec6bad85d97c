"""Localise: the pose from dead reckoning between sightings, corrected by what is seen.

The drive calibration is never quite right (battery, floor, wheels), so the pose that the
commands imply drifts. Landmarks stand still at known places: the two green balls of the
basket (arena settings) and every ball of the survey, taken from the known start pose (red
balls are never touched; blue ones until taken in). Each new frame, the balls seen are
matched to landmarks of their colour near where the pose puts them; the pose that best
explains the matches (a weighted 2-D fit: heading and position from two or more spread
landmarks, position alone from one) pulls the estimate part of the way toward it. When
nothing matches, the heading is searched; red landmarks are refined by what good fixes see;
the drive's gains and its yaw drift while moving are learned between fixes.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from behaviours.base import MissionBehaviour, Odometry
from behaviours.blackboard import CLOCK, DRIVE_GAINS, LANDMARKS, PLAN, POSE, SENT, SURVEY, TAKEN
from behaviours.config import ArenaSettings, DriveCalibration, LocaliseSettings
from perception.geometry import Pose2, from_frame, rotate, wrap
from perception.observation import COLORS, Observation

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

        Close the travel window with the displacement ``d`` the fixes show: fit the
        forward and lateral gains to every window so far (forward alone while there has been
        too little sideways motion). A window whose displacement no gain within the limits
        explains is left out (pushing against a wall once taught a forward gain of 0.6 on a
        drive at 1.02).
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


class Localise(MissionBehaviour):
    """Always SUCCESS; writes the pose, the learned drive gains and the landmarks.

    Always SUCCESS; writes ``/mission/pose``, the learned drive gains and, once the survey
    is in, the landmarks.
    """

    commands = False  # gathers data (or plans): never moves the robot
    reads = (SENT, POSE, SURVEY, LANDMARKS, PLAN, TAKEN)
    writes = (POSE, LANDMARKS, DRIVE_GAINS)

    def __init__(self, localise: LocaliseSettings, arena: ArenaSettings, drive: DriveCalibration,
                 name: str = "Localise") -> None:
        super().__init__(name)
        self.localise, self.arena, self.odometry = localise, arena, Odometry(drive)
        self.last_frame: int | None = None
        self.learner = GainLearner(localise)
        self.mark_var: dict[int, float] = {}  # each red landmark's variance, m²

    def start(self) -> Pose2:
        """The known start pose, world frame."""
        return Pose2(*self.arena.start)

    def greens(self) -> tuple[Landmark, Landmark]:
        """The basket's two green balls as landmarks, world frame."""
        arena = self.arena
        return (("green", arena.green_x_m, arena.green_half_spacing_m),
                ("green", arena.green_x_m, -arena.green_half_spacing_m))

    def landmarks(self) -> tuple[Landmark, ...]:
        """The landmarks now: the survey's balls not taken in, and the green ones."""
        marks = self.bb.get(LANDMARKS)
        survey = self.bb.get(SURVEY)
        if not marks and survey is not None:
            start = self.start()
            marks = tuple((colour, *from_frame(b.xy, start[:2], start[2]))
                          for colour in ("blue", "red") for b in getattr(survey, colour))
            marks += self.greens()
            self.bb.set(LANDMARKS, marks)
        plan, taken = self.bb.get(PLAN), self.bb.get(TAKEN)
        if marks and plan is not None and taken:  # a ball taken in is a landmark no more
            start = self.start()
            gone = [from_frame(plan.targets[k], start[:2], start[2]) for k in taken]
            marks = tuple(m for m in marks if m[0] != "blue" or
                          min(math.hypot(m[1] - g[0], m[2] - g[1]) for g in gone) > 0.05)
        return marks or self.greens()

    def update(self) -> Status:
        """Dead-reckons the pose, then corrects it by a new frame's landmarks."""
        now = self.bb.get(CLOCK)
        x, y, yaw = self.bb.get(POSE) or self.start()
        sent = self.bb.get(SENT)
        last = self.odometry.last
        moving_s = 0.0 if last is None or not (sent.forward or sent.left or sent.turn) \
            else now - last
        odo = self.odometry(now, sent)  # at calibration: gains are learned
        self.learner.step(*odo, yaw, moving_s)
        gains = self.learner.gains
        dx, dy = odo[0] * gains[0], odo[1] * gains[1]
        dyaw = odo[2] * gains[2] + self.learner.drift * moving_s
        mid_turn = Pose2(x, y, yaw + dyaw / 2)  # the body moved along its mid-turn heading
        pose = Pose2(*mid_turn.apply((dx, dy)), yaw + dyaw)
        obs = self.obs
        if obs is not None and obs.frame != self.last_frame:
            self.last_frame = obs.frame
            pose = self.correct(pose, obs)
        self.bb.set(POSE, pose)
        self.bb.set(DRIVE_GAINS, self.learner.gains)
        return Status.SUCCESS

    def green_pair(self, obs: Observation, pose: Pose2) -> list[Pair]:
        """Both green balls in view at their spacing, paired with the basket's two.

        Both green balls in view at their known spacing: they are the basket's, whatever
        the drift. They stand against the basket wall, so a camera that sees them faces that
        wall: the one on the robot's left is the one at world -y, whatever the pose says
        (a pose turned half round once read them the other way and stayed lost).
        """
        greens = [b for b in obs.green if b.range <= self.localise.max_range_m + 1.0]
        if len(greens) != 2:
            return []
        one, other = greens
        spacing = 2 * self.arena.green_half_spacing_m
        if abs(math.dist(one.xy, other.xy) - spacing) > self.localise.pair_spacing_tolerance_m:
            return []
        left, right = (one, other) if one.y > other.y else (other, one)
        g_pos, g_neg = self.greens()
        wl, wr = g_neg, g_pos  # facing world -x, the robot's left is world -y
        return [(left.xy, (wl[1], wl[2]), 1.0), (right.xy, (wr[1], wr[2]), 1.0)]

    def correct(self, pose: Pose2,
                obs: Observation) -> Pose2:
        """The pose corrected by the largest set of matches that agree.

        Match, then keep the largest set of matches that agree on one shift of the pose
        (a false blob, a pushed ball or a wrong match does not), and fit to those. Both green
        balls of the basket fix the pose alone.
        """
        localise, marks = self.localise, self.landmarks()
        pair = self.green_pair(obs, pose)
        if pair:
            inliers, k = pair, localise.pair_gain
        else:
            inliers, k = self.agreeing(self.matches(obs, pose, marks), pose), localise.gain
            if len(inliers) < localise.min_matches:
                inliers = self.search_heading(obs, pose, marks)
        if len(inliers) < localise.min_matches:
            return pose
        fix = fit_pose(inliers, pose[2], localise.min_spread_m)
        if spread(inliers) >= localise.min_spread_m:
            self.learner.good_fix(fix)
        # far landmarks fix the heading poorly, and the position inherits range × that error
        far = min(math.hypot(*p[0]) for p in inliers)
        k *= min(1.0, (localise.full_gain_range_m / far) ** 2)
        new = Pose2(pose[0] + k * (fix[0] - pose[0]), pose[1] + k * (fix[1] - pose[1]),
                    pose[2] + k * wrap(fix[2] - pose[2]))
        if not pair and all(math.dist(from_frame(q, pose[:2], pose[2]),
                                          from_frame(q, fix[:2], fix[2])) <= localise.agree_m
                            for q, _, _ in inliers):
            self.refine(inliers, fix)  # only while the pose was right already
        return new

    def refine(self, inliers: list[Pair], pose: Pose2) -> None:
        """Moves red landmarks that agreed with a fix toward where the fix puts them.

        Red balls that agreed with a fix (one the pose agreed with too) move their
        landmark toward where that fix puts them, weighed by how exactly each was seen
        (the survey saw them from afar; a red ball 0.2 m off its survey place was once
        driven into, unseen in the blind zone, where the memory put it by the pose).
        """
        localise, marks = self.localise, list(self.bb.get(LANDMARKS))
        start = self.start()
        for seen, mark, _ in inliers:
            i = next((j for j, m in enumerate(marks) if m[0] == "red" and (m[1], m[2]) == mark),
                     None)
            if i is None:
                continue
            if i not in self.mark_var:
                far = math.dist(mark, start[:2])
                self.mark_var[i] = (localise.sigma_m + localise.sigma_per_m2 * far * far) ** 2
            r = math.hypot(*seen)
            var = (localise.sigma_m + localise.sigma_per_m2 * r * r) ** 2 + \
                localise.refine_pose_sigma_m ** 2
            k = self.mark_var[i] / (self.mark_var[i] + var)
            wx, wy = from_frame(seen, pose[:2], pose[2])
            marks[i] = ("red", mark[0] + k * (wx - mark[0]), mark[1] + k * (wy - mark[1]))
            self.mark_var[i] *= 1.0 - k
        self.bb.set(LANDMARKS, tuple(marks))

    def search_heading(self, obs: Observation, pose: Pose2,
                       marks: tuple[Landmark, ...]) -> list[Pair]:
        """The matches under the turned heading most of them agree on, if enough.

        Nothing agrees where the pose puts the balls seen: is the heading off? Turned by
        up to ``search_deg`` either way, the turn under which most matches agree, if at
        least ``search_min_matches`` spread ones do (a pose turned 25° by a wrong turn gain
        once saw three landmarks and matched none, and stayed lost).
        """
        localise, best = self.localise, []
        steps = int(localise.search_deg / localise.search_step_deg)
        for k in sorted(range(-steps, steps + 1), key=abs)[1:]:
            turned = Pose2(pose[0], pose[1], pose[2] + math.radians(k * localise.search_step_deg))
            agree = self.agreeing(self.matches(obs, turned, marks), turned)
            if len(agree) > len(best) and len(agree) >= localise.search_min_matches and \
                    spread(agree) >= localise.min_spread_m:
                best = agree
        return best

    def matches(self, obs: Observation, pose: Pose2,
                marks: tuple[Landmark, ...]) -> list[Pair]:
        """Each ball seen with the nearest landmark of its colour, if near enough."""
        localise, pairs = self.localise, []
        for colour in COLORS:
            for b in getattr(obs, colour):
                if b.range > localise.max_range_m:
                    continue
                wx, wy = from_frame(b.xy, pose[:2], pose[2])
                near = min((m for m in marks if m[0] == colour),
                           key=lambda m: math.hypot(m[1] - wx, m[2] - wy), default=None)
                if near is None:
                    continue
                gate = localise.gate_m + localise.gate_per_m * b.range
                if math.hypot(near[1] - wx, near[2] - wy) <= gate:
                    sigma = localise.sigma_m + localise.sigma_per_m2 * b.range * b.range
                    pairs.append((b.xy, (near[1], near[2]), 1.0 / (sigma * sigma)))
        return pairs

    def agreeing(self, pairs: list[Pair], pose: Pose2) -> list[Pair]:
        """The largest subset of ``pairs`` whose shifts agree within ``agree_m``.

        The largest subset of ``pairs`` whose shifts (landmark minus where the pose puts
        the ball) agree within ``agree_m`` of one of them.
        """
        def shift(pair: Pair) -> tuple[float, float]:
            wx, wy = from_frame(pair[0], pose[:2], pose[2])
            return (pair[1][0] - wx, pair[1][1] - wy)
        shifts = [shift(p) for p in pairs]
        best: list[Pair] = []
        for a in shifts:
            agree = [p for p, b in zip(pairs, shifts, strict=True)
                     if math.dist(a, b) <= self.localise.agree_m]
            if len(agree) > len(best):
                best = agree
        return best
