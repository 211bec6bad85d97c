"""The intake calibration's behaviours: one blue ball pushed at a known pace, and counted.

``corral calibrate-intake`` (trees/tools/calibrate_intake.py) runs them in a tree of their
own. Each push: line the ball up ahead, push it with the mouth down at the band's pace,
drive back to where the push began and look for it refused (ahead of the mouth or
beside); if none is seen, drive forward, let the ball out where it began, back off and see
it come out. The camera counts each push; nothing is taken on the model's word.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from corral.behaviours.algorithms.intake import CountedPush, PushStart
from corral.behaviours.base import Condition, MissionBehaviour, proportional
from corral.behaviours.blackboard import INTAKE_ORIGIN, INTAKE_PUSHES, INTAKE_TRAVEL, SENT
from corral.behaviours.drive import DriveCalibration, Odometry
from corral.behaviours.settings import ArenaSettings, CalibrateIntakeSettings
from corral.perception.geometry import Point, Pose2, wrap
from corral.perception.observation import Observation

GAIN_PER_S = 2.0  # the drives to a place close this share of their error per second, 1/s
AHEAD_MAX_M = 2.0  # a blue ball farther than this is not the calibration's, m
CREEP_ABOVE_DEAD_BAND = 0.02  # the drives' last centimetres are at least this over it


def blue_ahead(obs: Observation | None, beyond_m: float, wide_m: float) -> list[Point]:
    """The blue balls seen beyond ``beyond_m`` ahead, within ``wide_m`` aside (robot frame)."""
    if obs is None:
        return []
    return [b.xy for b in obs.blue
            if beyond_m < b.xy[0] and abs(b.xy[1]) <= wide_m and b.range <= AHEAD_MAX_M]


def toward(error: float, full: float, largest: float, least: float = 0.0) -> float:
    """The calibration's proportional command closing ``error`` (``GAIN_PER_S``)."""
    return proportional(error, full, GAIN_PER_S, largest, least)


def creep(drive: DriveCalibration) -> float:
    """The least command that still moves the wheels: the dead band and a little."""
    return drive.dead_band + CREEP_ABOVE_DEAD_BAND


class DeadReckon(MissionBehaviour):
    """Always SUCCESS; moves ``/calibration/travel`` by what the commands sent moved the body.

    As calibrated (``behaviours.drive``): the pushes' paces and the drives back are as
    sure as the drive's calibration, which is why calibrate-drive comes first.
    """

    commands = False
    reads = (SENT, INTAKE_TRAVEL)
    writes = (INTAKE_TRAVEL,)

    def __init__(self, drive: DriveCalibration, name: str = "Dead-reckon the travel") -> None:
        super().__init__(name)
        self.odometry = Odometry(drive)

    def update(self) -> Status:
        """Adds this tick's motion."""
        df, dl, dth = self.odometry(self.now, self.bb.get(SENT))
        here = self.bb.get(INTAKE_TRAVEL)
        self.bb.set(INTAKE_TRAVEL, here.compose(Pose2(df, dl, dth)))
        return Status.SUCCESS


class LineUp(MissionBehaviour):
    """RUNNING while the ball is not ahead at the run-up's distance, centred; SUCCESS then.

    It faces the ball as it centres it: the drive's heading drifts, the ball's bearing
    does not. With no blue ball in view it holds still and asks for one (``unseen_s`` says how long
    it has waited: the simulated user's cue). A ball between ``near_m`` and ``far_m`` ahead
    is centred sideways; one nearer or farther is also driven to ``start_m``.
    """

    def __init__(self, name: str, test: CalibrateIntakeSettings, drive: DriveCalibration
                 ) -> None:
        super().__init__(name)
        self.test, self.cal = test, drive
        self.unseen_from: float | None = None

    def initialise(self) -> None:
        """Starts the wait."""
        self.unseen_from = self.now

    def unseen_s(self) -> float:
        """How long no blue ball has been in view while lining up, s."""
        return 0.0 if self.unseen_from is None else self.now - self.unseen_from

    def update(self) -> Status:
        """Centres the nearest blue ball ahead; waits for one."""
        test = self.test
        balls = blue_ahead(self.obs, 0.0, AHEAD_MAX_M)
        if not balls:
            if self.unseen_from is None:
                self.unseen_from = self.now
            self.drive()
            self.feedback_message = f"place a blue ball about {test.start_m:.2f} m straight ahead"
            return Status.RUNNING
        self.unseen_from = None
        x, y = min(balls, key=lambda p: math.hypot(*p))
        ex = 0.0 if test.near_m <= x <= test.far_m else x - test.start_m
        bearing = math.atan2(y, x)
        if abs(y) <= test.centre_m and ex == 0.0:
            self.drive()
            self.feedback_message = f"the ball {x:.2f} m ahead, centred"
            return Status.SUCCESS
        least = creep(self.cal)
        self.drive(forward=toward(ex, self.cal.forward_full_mps, test.line_up_speed, least),
                   left=toward(y, self.cal.lateral_full_mps, test.line_up_speed,
                               least if abs(y) > test.centre_m / 2 else 0.0),
                   turn=toward(bearing, math.radians(self.cal.turn_full_deg_s),
                               test.line_up_speed))
        self.feedback_message = f"lining up on the ball at ({x:.2f}, {y:+.3f}) m"
        return Status.RUNNING


class PushAt(MissionBehaviour):
    """RUNNING while pushing the ball ahead at ``speed_mps``, mouth down; SUCCESS past it.

    The ball is followed while in view, then dead-reckoned; the push ends ``push_past_m``
    past the mouth's middle, as the mission's does. FAILURE with no ball ahead at the start.
    Writes where it began (``/calibration/push_origin``).
    """

    reads = (INTAKE_TRAVEL, INTAKE_ORIGIN)
    writes = (INTAKE_ORIGIN,)

    def __init__(self, name: str, speed_mps: float, test: CalibrateIntakeSettings,
                 arena: ArenaSettings, drive: DriveCalibration) -> None:
        super().__init__(name)
        self.speed, self.test, self.cal = speed_mps, test, drive
        self.mouth_m = arena.body_length_m / 2 - arena.mouth_depth_m / 2  # its middle, ahead
        self.half_m = arena.mouth_half_width_m
        self.ball: Point | None = None
        self.began = 0.0

    def initialise(self) -> None:
        """Starts the push; a push a halt cut short goes on from where it was."""
        if self.ball is None:
            self.began = self.now

    def update(self) -> Status:
        """Pushes until the dead-reckoned ball is past the mouth."""
        here: Pose2 = self.bb.get(INTAKE_TRAVEL)
        seen = blue_ahead(self.obs, 0.0, self.half_m)
        if seen:  # the other blue things in view while the ball is, in the travel's frame
            target = min(seen, key=lambda p: p[0])
            start = self.bb.get(INTAKE_ORIGIN) if self.ball is not None else \
                PushStart(self.now, here)
            others = [*start.others]
            for p in blue_ahead(self.obs, 0.0, AHEAD_MAX_M):
                q = here.apply(p)
                if p != target and all(math.dist(q, o) > 0.1 for o in others):
                    others.append(q)
            self.ball = here.apply(target)
            self.bb.set(INTAKE_ORIGIN, PushStart(start.began, start.pose, tuple(others),
                                                 start.ball or self.ball))
        if self.ball is None:
            self.feedback_message = "no ball ahead to push"
            return Status.FAILURE
        bx, by = here.relative(self.ball)
        left = bx - self.mouth_m + self.test.push_past_m
        late = self.now - self.began > 2.0 * (left + self.mouth_m) / self.speed + 2.0
        if left <= 0.0 or late:
            self.drive()
            self.feedback_message = "pushed past" if left <= 0.0 else "pushed for too long"
            return Status.SUCCESS
        self.drive(forward=min(1.0, self.speed / self.cal.forward_full_mps),
                   left=toward(by, self.cal.lateral_full_mps, 0.2) if seen else 0.0)
        self.feedback_message = f"pushing at {self.speed:.2f} m/s, {left:.2f} m to go"
        return Status.RUNNING


class DriveAlong(MissionBehaviour):
    """RUNNING while driving to ``along_m`` ahead of where the push began, facing as it did.

    SUCCESS within ``tolerance_m`` and ``tolerance_deg``, dead-reckoned, or after ``max_s``
    (a wheel that will not creep the last centimetres).
    """

    reads = (INTAKE_TRAVEL, INTAKE_ORIGIN)

    def __init__(self, name: str, along_m: float, speed: float, drive: DriveCalibration,
                 tolerance_m: float = 0.015, tolerance_deg: float = 2.0,
                 max_s: float = 8.0) -> None:
        super().__init__(name)
        self.along, self.speed, self.cal = along_m, speed, drive
        self.tolerance, self.tolerance_yaw = tolerance_m, math.radians(tolerance_deg)
        self.max_s, self.began = max_s, 0.0

    def initialise(self) -> None:
        """Starts the clock."""
        self.began = self.now

    def update(self) -> Status:
        """Drives toward the place; SUCCESS there."""
        here: Pose2 = self.bb.get(INTAKE_TRAVEL)
        origin = self.bb.get(INTAKE_ORIGIN).pose
        ex, ey = here.relative(origin.apply((self.along, 0.0)))
        eyaw = wrap(origin.yaw - here.yaw)
        if (math.hypot(ex, ey) <= self.tolerance and abs(eyaw) <= self.tolerance_yaw) or \
                self.now - self.began > self.max_s:
            self.drive()
            return Status.SUCCESS
        least = creep(self.cal)
        self.drive(forward=toward(ex, self.cal.forward_full_mps, self.speed,
                                  least if abs(ex) > self.tolerance / 2 else 0.0),
                   left=toward(ey, self.cal.lateral_full_mps, self.speed,
                               least if abs(ey) > self.tolerance / 2 else 0.0),
                   turn=toward(eyaw, math.radians(self.cal.turn_full_deg_s), self.speed,
                               least if abs(eyaw) > self.tolerance_yaw / 2 else 0.0))
        self.feedback_message = f"{math.hypot(ex, ey):.2f} m to go"
        return Status.RUNNING


class Look(MissionBehaviour):
    """RUNNING, still, for ``look_s`` or until a blue ball is seen in its area; SUCCESS.

    Blue things in view when the push began, other than its ball, are not it.

    On success it records the push (``/calibration/pushes``): ``seen`` if a ball was seen
    in ``frames`` frames within ``within_m`` of one place (a still ball; a false blob
    comes and goes, elsewhere), else ``unseen`` (None: record nothing).
    """

    reads = (INTAKE_PUSHES, INTAKE_ORIGIN, INTAKE_TRAVEL)
    writes = (INTAKE_PUSHES,)

    def __init__(self, name: str, slot: int, speed_mps: float, test: CalibrateIntakeSettings,
                 area: tuple[float, float, float], seen: str, unseen: str | None) -> None:
        super().__init__(name)
        self.slot, self.speed, self.test = slot, speed_mps, test
        self.area, self.seen, self.unseen = area, seen, unseen  # (beyond, to, wide) m
        self.began = 0.0
        self.last_frame: int | None = None
        self.sightings: list[list[Point]] = []  # each frame's, in the area

    def initialise(self) -> None:
        """Starts the look."""
        self.began, self.last_frame, self.sightings = self.now, None, []

    def still_ball(self) -> Point | None:
        """A place with a sighting in ``seen_frames`` frames (the body still), or None."""
        frames, within = self.test.seen_frames, self.test.seen_within_m
        return next((p for frame in self.sightings for p in frame
                     if sum(any(math.dist(p, q) <= within for q in f) for f in self.sightings)
                     >= frames), None)

    def update(self) -> Status:
        """Gathers the frames' sightings in the area."""
        obs = self.obs
        if obs is not None and obs.frame != self.last_frame:
            self.last_frame = obs.frame
            beyond, to, wide = self.area
            here: Pose2 = self.bb.get(INTAKE_TRAVEL)
            others = [here.relative(q) for q in self.bb.get(INTAKE_ORIGIN).others]
            self.sightings.append([p for p in blue_ahead(obs, beyond, wide) if p[0] <= to and
                                   all(math.dist(p, q) > 2 * self.test.seen_within_m
                                       for q in others)])
        place = self.still_ball()
        if place is not None:
            self.record(self.seen if not self.unmoved(place) else "unclear")
            return Status.SUCCESS
        self.drive()
        if self.now - self.began < self.test.look_s:
            self.feedback_message = "looking"
            return Status.RUNNING
        if self.unseen is not None:
            self.record(self.unseen)
        return Status.SUCCESS

    def unmoved(self, place: Point) -> bool:
        """Whether ``place`` (robot frame) is where the push's ball was: not reached, not refused.

        Only a look for a refused ball asks (a refused ball is knocked on ahead).
        """
        return False

    def record(self, outcome: str) -> None:
        """Appends this push's outcome."""
        push = CountedPush(self.slot, self.speed, outcome, self.bb.get(INTAKE_ORIGIN).began)
        self.bb.set(INTAKE_PUSHES, [*self.bb.get(INTAKE_PUSHES), push])
        self.feedback_message = outcome


class LookForRefused(Look):
    """After the push, from its start: a blue ball ahead of the mouth or beside is refused.

    One still where the push's ball was is the ball not reached (the push fell short, or
    went aside): unclear, made again.
    """

    def unmoved(self, place: Point) -> bool:
        """Whether ``place`` is within 2 ``seen_within_m`` of the push's ball at its start."""
        start, here = self.bb.get(INTAKE_ORIGIN), self.bb.get(INTAKE_TRAVEL)
        return start.ball is not None and \
            math.dist(here.apply(place), start.ball) <= 2 * self.test.seen_within_m


class ConfirmIn(Look):
    """After letting the ball out, from the push's start: the ball seen come out was in.

    Not seen: unclear (the ball was lost, or the roller kept it), not counted.
    """


class LetOut(MissionBehaviour):
    """RUNNING with the lift up and the roller reversed for ``let_out_s``; SUCCESS then."""

    def __init__(self, name: str, let_out_s: float) -> None:
        super().__init__(name)
        self.let_out_s, self.began = let_out_s, 0.0

    def initialise(self) -> None:
        """Starts the clock."""
        self.began = self.now

    def update(self) -> Status:
        """Lift up, roller out, until the time is up."""
        if self.now - self.began >= self.let_out_s:
            self.drive(lift=1.0)
            return Status.SUCCESS
        self.drive(lift=1.0, roller=1.0)
        self.feedback_message = "letting the ball out"
        return Status.RUNNING


class Counted(Condition):
    """SUCCESS when push ``slot`` is counted (in or refused) in ``/calibration/pushes``."""

    reads = (INTAKE_PUSHES,)

    def __init__(self, slot: int, outcomes: tuple[str, ...] = ("in", "refused"),
                 name: str | None = None) -> None:
        super().__init__(name or f"Push {slot + 1} counted?")
        self.slot, self.outcomes = slot, outcomes

    def update(self) -> Status:
        """SUCCESS when a record of the slot has one of ``outcomes``."""
        done = any(p.slot == self.slot and p.outcome in self.outcomes
                   for p in self.bb.get(INTAKE_PUSHES))
        return Status.SUCCESS if done else Status.FAILURE


class Refused(Counted):
    """SUCCESS when push ``slot`` was seen refused."""

    def __init__(self, slot: int) -> None:
        super().__init__(slot, ("refused",), f"Push {slot + 1} refused?")
