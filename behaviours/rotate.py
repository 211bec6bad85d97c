"""RotateRoughAngle: the rough turn toward the next stop, closed on the corrected heading."""

from __future__ import annotations

import math

from py_trees.common import Status

from behaviours.base import MissionBehaviour
from behaviours.blackboard import (
    DRIVE_GAINS,
    HEADING_CORRECTION,
    PLAN,
    POSE,
    TAKEN,
    TURN_DONE,
)
from behaviours.config import DriveCalibration, RotateSettings
from behaviours.plan import planned_target
from perception.geometry import IDENTITY, Pose2, bearing, wrap

HOME = -1


class RotateRoughAngle(MissionBehaviour):
    """Turns until Localise's heading reaches the rough angle's end.

    The end heading is fixed when the turn first starts: the first turn is the plan's (from
    the known start, with its nudge); later ones face the bearing, from the landmark-
    corrected pose, of where the survey saw the stop's ball (toward home, of the basket),
    so what dodges and searches turned needs no bookkeeping; a stage with no surveyed ball
    turns the plan's angle and ``/mission/heading_correction`` (which it then clears). The
    turn is closed on the landmark-corrected heading, so a drive that turns more or less
    than its calibration says still ends where it should. The end is kept in
    ``/mission/turn_done``, so a turn halted by the safety guard resumes, not restarts; a
    turn that takes far longer than it should (a heading that never settles) ends anyway.
    """

    stage = "rough turns"

    reads = (PLAN, HEADING_CORRECTION, TURN_DONE, POSE, DRIVE_GAINS, TAKEN)
    writes = (HEADING_CORRECTION, TURN_DONE)

    def __init__(self, index: int, rotate: RotateSettings, drive: DriveCalibration,
                 basket: tuple[float, float] = (0.0, 0.0),
                 start: Pose2 = IDENTITY) -> None:
        super().__init__("Rotate home" if index == HOME else f"Rotate to ball {index + 1}")
        self.index, self.rotate, self.basket, self.start = index, rotate, basket, start
        self.rate = drive.turn_rate(rotate.speed)
        self.end, self.deadline = 0.0, 0.0

    def initialise(self) -> None:
        """Aims the turn, or resumes one a halt interrupted."""
        done = dict(self.bb.get(TURN_DONE))
        yaw = self.bb.get(POSE)[2]
        if self.name in done:
            self.end, left_s = done[self.name]
        else:
            plan = self.bb.get(PLAN)
            aim = self.basket if self.index == HOME else planned_target(
                plan, self.index, self.start, self.bb.get(TAKEN)) if self.index > 0 else None
            if aim is not None:  # from where the robot is, not the plan
                angle = wrap(bearing(self.bb.get(POSE)[:2], aim) - yaw)
            else:
                planned = plan.angles[self.index] if self.index < len(plan.order) else 0.0
                angle = planned + self.bb.get(HEADING_CORRECTION)
            self.end = yaw + angle
            self.bb.set(HEADING_CORRECTION, 0.0)
            gain = self.bb.get(DRIVE_GAINS)[2]
            left_s = self.rotate.patience * abs(angle) / (self.rate * gain) + 1.0
            if abs(angle) < math.radians(self.rotate.tolerance_deg):
                left_s = 0.0
        self.deadline = self.now + left_s

    def update(self) -> Status:
        """Turns until facing the aim or out of time."""
        remaining = wrap(self.end - self.bb.get(POSE)[2])
        finished = abs(remaining) <= math.radians(self.rotate.tolerance_deg) or \
            self.now >= self.deadline
        done = dict(self.bb.get(TURN_DONE))  # a finished turn resumes as finished
        done[self.name] = (self.end, 0.0 if finished else self.deadline - self.now)
        self.bb.set(TURN_DONE, done)
        if finished:
            self.feedback_message = "facing the aim" if self.now < self.deadline else "time up"
            return Status.SUCCESS
        gain = self.bb.get(DRIVE_GAINS)[2]
        step = self.rate * gain / 30.0  # slow down over the last frame's worth of turn
        speed = self.rotate.speed * min(1.0, max(0.3, abs(remaining) / max(step * 3, 1e-6)))
        self.drive(turn=math.copysign(speed, remaining))
        self.feedback_message = f"{math.degrees(remaining):+.0f}° to go"
        return Status.RUNNING
