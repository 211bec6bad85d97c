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

from corral.behaviours.algorithms.fixes import (
    GainLearner,
    Landmark,
    Pair,
    basket_pairs,
    fit_pose,
    spread,
)
from corral.behaviours.base import MissionBehaviour, Odometry
from corral.behaviours.blackboard import (
    CLOCK,
    DRIVE_GAINS,
    LANDMARKS,
    PLAN,
    POSE,
    SENT,
    SURVEY,
    TAKEN,
    YAW_DRIFT,
)
from corral.behaviours.settings import ArenaSettings, DriveCalibration, LocaliseSettings
from corral.perception.geometry import Pose2, from_frame, wrap
from corral.perception.observation import COLORS, Observation


class Localise(MissionBehaviour):
    """Always SUCCESS; writes the pose, the learned drive gains and the landmarks.

    Always SUCCESS; writes ``/mission/pose``, the learned drive gains and, once the survey
    is in, the landmarks.
    """

    commands = False  # gathers data (or plans): never moves the robot
    reads = (SENT, POSE, SURVEY, LANDMARKS, PLAN, TAKEN)
    writes = (POSE, LANDMARKS, DRIVE_GAINS, YAW_DRIFT)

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
        self.bb.set(YAW_DRIFT, self.learner.drift)
        return Status.SUCCESS

    def green_pair(self, obs: Observation, pose: Pose2) -> list[Pair]:
        """Both green balls in view at their spacing, paired with the basket's two.

        Two green balls at their known spacing are the basket's, whatever the drift. They
        stand against the basket wall, so a camera that sees them faces that wall: the one
        on the robot's left is the one at world -y, whatever the pose says.
        """
        greens = [b.xy for b in obs.green if b.range <= self.localise.max_range_m + 1.0]
        return basket_pairs(greens, self.arena.green_x_m, self.arena.green_half_spacing_m,
                            self.localise.pair_spacing_tolerance_m)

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

        Only fixes the pose agreed with too count. Each landmark moves by how exactly it
        was seen against how exactly the survey saw it (from afar).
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

        Called when nothing agrees where the pose puts the balls seen: the heading may be
        off. It tries turns of up to ``search_deg`` either way and keeps the one under which
        most matches agree, if at least ``search_min_matches`` spread ones do.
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
