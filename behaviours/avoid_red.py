"""AvoidRed: a diagonal dodge away from a red ball in the path, then a turn back to the
target; the turn is recorded so the next rough angle makes up for it."""

from __future__ import annotations

import math

from py_trees.common import Status

from behaviours.base import MissionBehaviour
from behaviours.blackboard import HEADING_CORRECTION, PUSHING, RED_MEMORY, SENT
from behaviours.config import AvoidSettings, DriveCalibration
from behaviours.track_blue import pick_target
from perception.observation import Observation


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


class AvoidRed(MissionBehaviour):
    """FAILURE when no red ball blocks the path (the next branch acts); RUNNING while
    dodging and turning back."""

    reads = (PUSHING, HEADING_CORRECTION, RED_MEMORY, SENT)
    writes = (HEADING_CORRECTION,)

    def __init__(self, s: AvoidSettings, drive: DriveCalibration, corridor_m: float,
                 goal: bool = False, name: str = "AvoidRed") -> None:
        super().__init__(name)
        self.s, self.cal, self.goal, self.corridor_m = s, drive, goal, corridor_m
        self.phase = "idle"
        self.side, self.profile = 1.0, (0.0, 0.0)
        self.since = self.last = self.turned = self.turn_dir = 0.0

    def nearest_in(self, band_m: float) -> tuple[float, float] | None:
        """The nearest red ball, seen or remembered, within ``band_m`` of the path ahead (or
        not yet ``behind_m`` behind): ``band_m`` triggers a dodge, ``clear_m`` ends it."""
        s = self.s
        ahead = [p for p in self.bb.get(RED_MEMORY) if abs(p[1]) < band_m
                 and -s.behind_m < p[0] < s.trigger_m]
        return min(ahead, key=lambda p: p[0], default=None)

    def choose_side(self, red: tuple[float, float]) -> float:
        """Away from the ball, unless another red ball waits on that side and not on the
        other; +1 is left."""
        s = self.s

        def room(side: float) -> float:
            others = [p for p in self.bb.get(RED_MEMORY) if math.dist(p, red) > 0.05
                      and -s.behind_m - 0.1 < p[0] < s.trigger_m and 0.0 <= side * p[1]]
            return min((side * p[1] for p in others), default=math.inf)
        away = -1.0 if red[1] > 0 else 1.0
        if room(away) >= s.side_room_m:
            return away
        return -away if room(-away) > room(away) else away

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
            red = self.nearest_in(s.band_m)
            sent = self.bb.get(SENT)
            if red is None or self.bb.get(PUSHING) or (sent.forward <= 0.0 and sent.left == 0.0):
                return Status.FAILURE  # nothing ahead, or turning on the spot
            self.side = self.choose_side(red)
            near = red[0] < s.near_m
            self.profile = (s.near_forward, s.near_lateral) if near else (
                s.far_forward, s.far_lateral)
            self.since, self.phase = now, "dodge"
        if self.phase == "dodge":
            red = self.nearest_in(s.clear_m)
            if red is not None and now - self.since < s.max_dodge_s:
                self.drive(forward=self.profile[0], left=self.side * self.profile[1])
                self.feedback_message = "dodge " + ("left" if self.side > 0 else "right")
                return Status.RUNNING
            self.phase, self.since, self.last, self.turned, self.turn_dir = (
                "turn back", now, now, 0.0, 0.0)
        self.turned += self.turn_dir * self.cal.turn_rate(s.turn_speed) * (now - self.last)
        self.last = now
        bearing = target_bearing(self.obs, self.goal, self.corridor_m)
        if bearing is None or abs(bearing) <= math.radians(s.turn_back_deg) or \
                now - self.since > s.max_turn_back_s:
            self._finish()
            return Status.FAILURE
        self.turn_dir = math.copysign(1.0, bearing)
        self.drive(turn=self.turn_dir * s.turn_speed)
        self.feedback_message = f"turn back {math.degrees(bearing):+.0f}°"
        return Status.RUNNING
