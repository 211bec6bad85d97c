"""AvoidRed: a diagonal dodge away from a red ball in the path, then a turn back to the
target; the turn is recorded so the next rough angle makes up for it."""

from __future__ import annotations

import math

from py_trees.common import Status

from behaviours.base import MissionBehaviour
from behaviours.blackboard import HEADING_CORRECTION, PUSHING
from behaviours.config import AvoidSettings, DriveCalibration
from perception.observation import Ball, Observation


def target_bearing(obs: Observation, goal: bool) -> float | None:
    """Bearing of what the robot is heading for: the blue ball nearest the centre, or the
    middle of the green balls on the way home."""
    if goal:
        if not obs.green:
            return None
        x = sum(b.x for b in obs.green) / len(obs.green)
        y = sum(b.y for b in obs.green) / len(obs.green)
        return math.atan2(y, x)
    return min((math.atan2(b.y, b.x) for b in obs.blue), key=abs, default=None)


class AvoidRed(MissionBehaviour):
    """FAILURE when no red ball blocks the path (the next branch acts); RUNNING while
    dodging and turning back."""

    reads = (PUSHING, HEADING_CORRECTION)
    writes = (HEADING_CORRECTION,)

    def __init__(self, s: AvoidSettings, drive: DriveCalibration, goal: bool = False,
                 name: str = "AvoidRed") -> None:
        super().__init__(name)
        self.s, self.cal, self.goal = s, drive, goal
        self.phase = "idle"
        self.side, self.profile = 1.0, (0.0, 0.0)
        self.since = self.until = self.last = self.turned = self.turn_dir = 0.0

    def blocking(self) -> Ball | None:
        s = self.s
        ahead = [b for b in self.obs.red if abs(b.y) < s.band_m and 0.0 < b.x < s.trigger_m]
        return min(ahead, key=lambda b: b.range, default=None)

    def initialise(self) -> None:
        self.phase = "idle"

    def terminate(self, new_status: Status) -> None:
        if self.phase == "turn back":  # halted while turning: the turn still counts
            self._finish()

    def _finish(self) -> None:
        self.bb.set(HEADING_CORRECTION, self.bb.get(HEADING_CORRECTION) - self.turned)
        self.phase, self.turned, self.turn_dir = "idle", 0.0, 0.0

    def update(self) -> Status:
        s, now = self.s, self.now
        if self.phase == "idle":
            red = self.blocking()
            if red is None or self.bb.get(PUSHING):
                return Status.FAILURE
            self.side = -1.0 if red.y > 0 else 1.0  # away from the ball
            near = red.x < s.near_m
            self.profile = (s.near_forward, s.near_lateral) if near else (
                s.far_forward, s.far_lateral)
            shift = s.clear_m - abs(red.y)  # open loop: the ball may leave the image
            self.since = now
            self.until = now + min(s.max_dodge_s, shift / (self.profile[1]
                                                           * self.cal.lateral_full_mps))
            self.phase = "dodge"
        if self.phase == "dodge":
            if now < self.until:
                self.drive(forward=self.profile[0], left=self.side * self.profile[1])
                self.feedback_message = "dodge " + ("left" if self.side > 0 else "right")
                return Status.RUNNING
            self.phase, self.since, self.last, self.turned, self.turn_dir = (
                "turn back", now, now, 0.0, 0.0)
        self.turned += self.turn_dir * self.cal.turn_rate(s.turn_speed) * (now - self.last)
        self.last = now
        bearing = target_bearing(self.obs, self.goal)
        if bearing is None or abs(bearing) <= math.radians(s.turn_back_deg) or \
                now - self.since > s.max_turn_back_s:
            self._finish()
            return Status.FAILURE
        self.turn_dir = math.copysign(1.0, bearing)
        self.drive(turn=self.turn_dir * s.turn_speed)
        self.feedback_message = f"turn back {math.degrees(bearing):+.0f}°"
        return Status.RUNNING
