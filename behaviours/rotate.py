"""RotateRoughAngle: the open-loop turn by the planned angle plus any off-plan correction."""

from __future__ import annotations

import math

from py_trees.common import Status

from behaviours.base import MissionBehaviour
from behaviours.blackboard import COLLECTED, HEADING_CORRECTION, PLAN, SKIPPED, TURN_DONE
from behaviours.config import DriveCalibration, RotateSettings

HOME = -1


class RotateRoughAngle(MissionBehaviour):
    """Turns at the calibrated rate for |angle| / rate seconds of ``/clock/now``.

    The angle is fixed when the turn first starts (the plan's angle for this stop, plus
    ``/mission/heading_correction``, which it then clears). Progress is kept in
    ``/mission/turn_done``, so a turn halted by the safety guard resumes, not restarts."""

    reads = (PLAN, HEADING_CORRECTION, TURN_DONE, COLLECTED, SKIPPED)
    writes = (HEADING_CORRECTION, TURN_DONE)

    def __init__(self, index: int, s: RotateSettings, drive: DriveCalibration) -> None:
        super().__init__("Rotate home" if index == HOME else f"Rotate to ball {index + 1}")
        self.index, self.s = index, s
        self.rate = drive.turn_rate(s.speed)
        self.angle, self.started = 0.0, 0.0

    def _planned(self) -> float:
        plan = self.bb.get(PLAN)
        if self.index != HOME:
            return plan.angles[self.index] if self.index < len(plan.order) else 0.0
        exact = plan.unseen == 0 and self.bb.get(SKIPPED) == 0
        return plan.angles[len(plan.order)] if exact else 0.0

    def initialise(self) -> None:
        done = dict(self.bb.get(TURN_DONE))
        if self.name in done:
            self.angle, elapsed = done[self.name]
        else:
            self.angle, elapsed = self._planned() + self.bb.get(HEADING_CORRECTION), 0.0
            self.bb.set(HEADING_CORRECTION, 0.0)
        self.started = self.now - elapsed

    def update(self) -> Status:
        elapsed = min(self.now - self.started, abs(self.angle) / self.rate)
        done = dict(self.bb.get(TURN_DONE))
        done[self.name] = (self.angle, elapsed)
        self.bb.set(TURN_DONE, done)
        if elapsed >= abs(self.angle) / self.rate - 1e-6:  # clock sums are not exact
            return Status.SUCCESS
        self.drive(turn=math.copysign(self.s.speed, self.angle))
        self.feedback_message = f"{math.degrees(self.angle):+.0f}°"
        return Status.RUNNING
