"""AvoidRed: a diagonal dodge away from a red ball in the path, then a turn back to the
target; the turn is recorded so the next rough angle makes up for it.

Three behaviours in a memory Sequence: the condition "is a red ball in the path?", the
dodge, and the turn back. The Sequence sits under a SuccessIsFailure decorator, so once the
turn back is done the next branch (tracking, or the approach to the basket) acts."""

from __future__ import annotations

import dataclasses
import math

import py_trees
from py_trees.common import Status
from py_trees.composites import Sequence
from py_trees.decorators import SuccessIsFailure

from behaviours.base import MissionBehaviour
from behaviours.blackboard import HEADING_CORRECTION, PUSHING, RED_MEMORY, SENT
from behaviours.config import AvoidSettings, DriveCalibration
from behaviours.track_blue import pick_target
from perception.geometry import Point
from perception.observation import Observation
from transport.codec import MotionCommand


def target_bearing(obs: Observation, goal: bool, corridor_m: float) -> float | None:
    """Bearing of what the robot is heading for: TrackBlue's target, or the middle of the
    green balls on the way home."""
    if goal:
        if not obs.green:
            return None
        x = sum(b.x for b in obs.green) / len(obs.green)
        y = sum(b.y for b in obs.green) / len(obs.green)
        return math.atan2(y, x)
    ball = pick_target(obs.blue, corridor_m)
    return None if ball is None else math.atan2(ball.y, ball.x)


def nearest_in(reds: tuple[Point, ...], s: AvoidSettings, band_m: float,
               ahead_m: float | None = None) -> Point | None:
    """The nearest red ball, seen or remembered, within ``band_m`` of the path ahead, nearer
    than ``ahead_m`` (default ``trigger_m``) or not yet ``behind_m`` behind: ``band_m``
    triggers a dodge, ``clear_m`` ends it, ``slow_band_m`` slows the approach."""
    reach = s.trigger_m if ahead_m is None else ahead_m
    ahead = [p for p in reds if abs(p[1]) < band_m and -s.behind_m < p[0] < reach]
    return min(ahead, key=lambda p: p[0], default=None)


def choose_side(reds: tuple[Point, ...], red: Point, s: AvoidSettings) -> float:
    """Away from the ball, unless another red ball waits on that side and not on the other;
    +1 is left."""
    def room(side: float) -> float:
        others = [p for p in reds if math.dist(p, red) > 0.05
                  and -s.behind_m - 0.1 < p[0] < s.trigger_m and 0.0 <= side * p[1]]
        return min((side * p[1] for p in others), default=math.inf)
    away = -1.0 if red[1] > 0 else 1.0
    if room(away) >= s.side_room_m:
        return away
    return -away if room(-away) > room(away) else away


class RedInPath(MissionBehaviour):
    """SUCCESS when a red ball blocks the path while the robot drives; FAILURE otherwise,
    and always during the forced push or a turn on the spot (which sweeps red balls through
    the band without driving at them)."""

    reads = (PUSHING, RED_MEMORY, SENT)

    def __init__(self, s: AvoidSettings, name: str) -> None:
        super().__init__(name)
        self.s = s

    def update(self) -> Status:
        sent = self.bb.get(SENT)
        if self.bb.get(PUSHING) or (sent.forward <= 0.0 and sent.left == 0.0):
            return Status.FAILURE
        red = nearest_in(self.bb.get(RED_MEMORY), self.s, self.s.band_m)
        return Status.FAILURE if red is None else Status.SUCCESS


class Dodge(MissionBehaviour):
    """RUNNING while driving diagonally away from the red ball in the path; SUCCESS once it
    is ``clear_m`` aside or behind, or after ``max_dodge_s``. The side and the profile are
    chosen once, when the dodge begins; a dodge that ran out of time without clearing
    the ball (a wall, or the wall filter, in the way) makes the next one go the other way,
    so two dodges never repeat the same blocked move."""

    reads = (RED_MEMORY,)

    def __init__(self, s: AvoidSettings, name: str) -> None:
        super().__init__(name)
        self.s = s
        self.side, self.profile, self.since = 1.0, (0.0, 0.0), 0.0
        self.blocked: float | None = None  # the side of the last dodge that did not clear

    def initialise(self) -> None:
        s, reds = self.s, self.bb.get(RED_MEMORY)
        red = nearest_in(reds, s, s.band_m) or (0.0, 0.0)
        self.side = choose_side(reds, red, s)
        if self.blocked == self.side:
            self.side = -self.side
        self.blocked = None
        near = red[0] < s.near_m
        self.profile = (s.near_forward, s.near_lateral) if near else (
            s.far_forward, s.far_lateral)
        self.since = self.now

    def update(self) -> Status:
        s = self.s
        if nearest_in(self.bb.get(RED_MEMORY), s, s.clear_m) is None:
            return Status.SUCCESS
        if self.now - self.since >= s.max_dodge_s:
            self.blocked = self.side
            return Status.SUCCESS
        self.drive(forward=self.profile[0], left=self.side * self.profile[1])
        self.feedback_message = "dodge " + ("left" if self.side > 0 else "right")
        return Status.RUNNING


class TurnBack(MissionBehaviour):
    """RUNNING while turning on the spot back to the target; SUCCESS when facing it, when it
    is not in view, or after ``max_turn_back_s``. What it turned, also when halted, goes
    into ``/mission/heading_correction``."""

    reads = (HEADING_CORRECTION,)
    writes = (HEADING_CORRECTION,)

    def __init__(self, s: AvoidSettings, drive: DriveCalibration, corridor_m: float,
                 goal: bool, name: str) -> None:
        super().__init__(name)
        self.s, self.cal, self.corridor_m, self.goal = s, drive, corridor_m, goal
        self.since = self.last = self.turned = self.turn_dir = 0.0

    def initialise(self) -> None:
        self.since = self.last = self.now
        self.turned = self.turn_dir = 0.0

    def terminate(self, new_status: Status) -> None:
        self.bb.set(HEADING_CORRECTION, self.bb.get(HEADING_CORRECTION) - self.turned)
        self.turned = self.turn_dir = 0.0  # recorded once, however often it is stopped

    def update(self) -> Status:
        s, now = self.s, self.now
        self.turned += self.turn_dir * self.cal.turn_rate(s.turn_speed) * (now - self.last)
        self.last = now
        bearing = target_bearing(self.obs, self.goal, self.corridor_m)
        if bearing is None or abs(bearing) <= math.radians(s.turn_back_deg) or \
                now - self.since > s.max_turn_back_s:
            return Status.SUCCESS
        self.turn_dir = math.copysign(1.0, bearing)
        self.drive(turn=self.turn_dir * s.turn_speed)
        self.feedback_message = f"turn back {math.degrees(bearing):+.0f}°"
        return Status.RUNNING


def avoid_red(s: AvoidSettings, drive: DriveCalibration, corridor_m: float, tag: str,
              goal: bool = False) -> py_trees.behaviour.Behaviour:
    """FAILURE when no red ball blocks the path, or once dodged and turned back (the next
    branch acts); RUNNING while dodging and turning back."""
    steps = Sequence(f"Dodge red {tag}", memory=True, children=[
        RedInPath(s, f"Red in path {tag}?"), Dodge(s, f"Dodge {tag}"),
        TurnBack(s, drive, corridor_m, goal, f"Turn back {tag}")])
    return SuccessIsFailure(f"AvoidRed {tag}", steps)


class SlowNearRed:
    """A command filter, after the tree: near a red ball ahead of the path the forward
    speed is capped, so a dodge that begins there has room to clear it whatever the drive's
    true speed (a fast approach left a slow-calibrated robot no room)."""

    name = "Slow near red balls"
    reads = (RED_MEMORY,)

    def __init__(self, s: AvoidSettings) -> None:
        self.s = s

    def __call__(self, cmd: MotionCommand, values: dict[str, object]) -> MotionCommand:
        s = self.s
        reds: tuple[Point, ...] = values[RED_MEMORY] or ()  # type: ignore[assignment]
        if cmd.forward <= s.slow_forward or \
                nearest_in(reds, s, s.slow_band_m, s.slow_within_m) is None:
            return cmd
        return dataclasses.replace(cmd, forward=s.slow_forward)
