"""Localise: the pose from dead reckoning between sightings, corrected by what is seen.

The drive calibration is never quite right (battery, floor, wheels), so the pose that the
commands imply drifts. Landmarks stand still at known places: the two green balls of the
basket (arena settings) and every ball of the survey, taken from the known start pose (red
balls are never touched; blue ones until taken in). Each new frame, the balls seen are
matched to landmarks of their colour near where the pose puts them; the pose that best
explains the matches (a weighted 2-D fit) is checked against the filter's own doubt, then
each match corrects the filter (algorithms/pose_filter.py: an EKF that also holds the
drive's gains and yaw drift, so they are learned from the same fixes). When nothing
matches, the heading is searched; red landmarks are refined by what good fixes see.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from corral.behaviours.algorithms.fixes import Landmark, Pair, basket_pairs, fit_pose, spread
from corral.behaviours.algorithms.pose_filter import PoseFilter
from corral.behaviours.base import MissionBehaviour
from corral.behaviours.blackboard import (
    CLOCK,
    DRIVE_GAINS,
    GAINS_SIGMA,
    LANDMARKS,
    PLAN,
    POSE,
    POSE_COV,
    POSE_FIX,
    RESPONSE_ERROR,
    SENT,
    SURVEY,
    TAKEN,
    WHEELS,
    YAW_DRIFT,
)
from corral.behaviours.drive import DriveCalibration, Odometry
from corral.behaviours.settings import ArenaSettings, LocaliseSettings
from corral.perception.geometry import Point, Pose2, from_frame
from corral.perception.observation import COLORS, Observation


class Localise(MissionBehaviour):
    """Always SUCCESS; writes the pose, the learned drive gains and the landmarks.

    Always SUCCESS; writes ``/mission/pose`` and its covariance, the learned drive gains
    and, once the survey is in, the landmarks.
    """

    commands = False  # gathers data (or plans): never moves the robot
    reads = (SENT, POSE, SURVEY, LANDMARKS, PLAN, TAKEN)
    writes = (POSE, POSE_COV, LANDMARKS, DRIVE_GAINS, GAINS_SIGMA, YAW_DRIFT, RESPONSE_ERROR,
              WHEELS, POSE_FIX)

    def __init__(self, localise: LocaliseSettings, arena: ArenaSettings, drive: DriveCalibration,
                 name: str = "Localise") -> None:
        super().__init__(name)
        self.localise, self.arena, self.odometry = localise, arena, Odometry(drive)
        self.last_frame: int | None = None
        self.filter = PoseFilter(self.start(), localise.noise(drive))
        self.mark_var: dict[int, float] = {}  # each red landmark's variance, m²
        self.noise_scale = 1.0  # the fixes' noise as their innovations show it, factor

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
        """Predicts the pose from the commands sent, then corrects it by a new frame's landmarks."""
        now, pose, sent = self.bb.get(CLOCK), self.bb.get(POSE), self.bb.get(SENT)
        if pose is not None and tuple(pose) != self.filter.pose:
            self.filter.place(Pose2(*pose))  # set from outside (a test, a restart)
        last = self.odometry.last
        dt = 0.0 if last is None else now - last
        cal = self.odometry.cal  # at gain 1; the response as calibrated plus as learned
        odo = self.odometry(now, sent, response_s=cal.response_s(self.filter.response_error))
        moving_s = dt if self.odometry.acting_moves else 0.0  # what the wheels act on drifts
        self.filter.predict(odo, moving_s, dt, self.odometry.per_response)
        obs, predicted = self.obs, self.filter.pose
        if obs is not None and obs.frame != self.last_frame:
            self.last_frame = obs.frame
            self.correct(obs)
        self.bb.set(POSE_FIX, None if self.filter.pose == predicted else
                    (Pose2(*predicted), Pose2(*self.filter.pose)))
        self.bb.set(POSE, self.filter.pose)
        self.bb.set(POSE_COV, self.filter.cov)
        self.bb.set(DRIVE_GAINS, self.filter.gains)
        self.bb.set(GAINS_SIGMA, self.filter.gains_sigma)
        self.bb.set(YAW_DRIFT, self.filter.drift)
        self.bb.set(RESPONSE_ERROR, self.filter.response_error)
        self.bb.set(WHEELS, self.odometry)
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

    def correct(self, obs: Observation) -> None:
        """Corrects the filter by the largest set of matches that agree.

        Match, then keep the largest set of matches that agree on one shift of the pose
        (a false blob, a pushed ball or a wrong match does not), and update by each of
        those. Both green balls of the basket are enough alone. When the set agrees on a pose
        the filter holds impossible, the filter doubts itself first (``PoseFilter.doubt``).
        """
        localise, marks, pose = self.localise, self.landmarks(), self.filter.pose
        inliers, matched = self.green_pair(obs, pose), None
        if inliers and not self.believable(inliers):
            matched = self.matches(obs, pose, marks)
            if matched:
                inliers = []  # a false green blob at the spacing from a true one: match as any
        pair = bool(inliers)
        if not pair:
            matched = self.matches(obs, pose, marks) if matched is None else matched
            inliers = self.agreeing(matched, pose)
            if len(inliers) < localise.min_matches:
                inliers = self.search_heading(obs, pose, marks)
        if len(inliers) < localise.min_matches:
            return
        fix = fit_pose(inliers, pose[2], localise.min_spread_m)
        self.filter.doubt(Pose2(fix[0] - pose[0], fix[1] - pose[1], fix[2] - pose[2]),
                          localise.doubt_gate)
        for seen, mark, _ in inliers:
            self.adapt(self.filter.update(seen, mark, self.noise(seen)))
        if not pair and all(math.dist(from_frame(q, pose[:2], pose[2]),
                                      from_frame(q, fix[:2], fix[2])) <= localise.agree_m
                            for q, _, _ in inliers):
            self.refine(inliers, fix)  # only while the pose was right already

    def noise(self, seen: Point) -> float:
        """A fix's noise for a ball seen at robot-frame ``seen``, m."""
        localise = self.localise
        return self.noise_scale * localise.fix_inflation * localise.sigma_at(math.hypot(*seen))

    def believable(self, pairs: list[Pair]) -> bool:
        """True when each ball of a green pair is within ``pair_gate`` σ of its landmark.

        Two green balls at the basket's spacing fix the pose alone, but a false green blob
        (a distractor beyond the wall) at that spacing from a true green ball makes a pair
        too, and a close one would throw a sure pose a metre away. Far off where the pose
        expects them while other balls seen match their landmarks where it expects them,
        the pair is matched like any sighting instead; with none matching (the pose is
        lost), the pair is taken: it is the way back.
        """
        gate = self.localise.pair_gate
        return all(self.filter.distance(seen, mark, self.noise(seen)) <= gate
                   for seen, mark, _ in pairs)

    def adapt(self, nis: float) -> None:
        """Moves the fixes' noise scale toward what their innovations show.

        An honest filter's normalised innovation squared averages 2 (a point in 2-D):
        smaller, the fixes are better than assumed (this robot's camera, its floor) and σ is
        wider than the errors; larger, worse. Each fix moves the scale's square a share
        ``noise_adapt`` of the way, within ``noise_scale_limits``.
        """
        localise = self.localise
        lo, hi = min(localise.noise_scale_limits), max(localise.noise_scale_limits)
        square = self.noise_scale ** 2 * (1.0 + localise.noise_adapt * (min(nis, 18.0) / 2 - 1))
        self.noise_scale = min(hi, max(lo, math.sqrt(max(square, 0.0))))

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
                self.mark_var[i] = localise.sigma_at(far) ** 2
            r = math.hypot(*seen)
            var = localise.sigma_at(r) ** 2 + \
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
        localise, best = self.localise, list[Pair]()
        seen = sum(b.range <= localise.max_range_m for c in COLORS for b in getattr(obs, c))
        if seen < localise.search_min_matches:
            return best  # too few balls in range for any heading to gather enough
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
                    sigma = localise.sigma_at(b.range)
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
