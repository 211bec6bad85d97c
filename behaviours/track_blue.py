"""TrackBlue: drive onto the blue ball nearest the image centre, sideways corrections only,
so the heading stays the planned one; then a forced push takes it in."""

from __future__ import annotations

import math

from py_trees.common import Status

from behaviours.base import MissionBehaviour, clamp
from behaviours.blackboard import COLLECTED, PUSHING
from behaviours.config import DriveCalibration, TrackSettings


class TrackBlue(MissionBehaviour):
    """RUNNING while approaching or pushing, SUCCESS once the push is done (the ball counts as
    collected), FAILURE when this tick's Observation shows no blue ball. It never steers by a
    position older than the current Observation: it keeps none."""

    reads = (COLLECTED,)
    writes = (COLLECTED, PUSHING)

    def __init__(self, s: TrackSettings, drive: DriveCalibration,
                 name: str = "TrackBlue") -> None:
        super().__init__(name)
        self.s, self.cal = s, drive
        self.push_until: float | None = None

    def initialise(self) -> None:
        self.push_until = None

    def terminate(self, new_status: Status) -> None:
        self.bb.set(PUSHING, False)

    def update(self) -> Status:
        s = self.s
        if self.push_until is not None:
            if self.now >= self.push_until:
                self.bb.set(COLLECTED, self.bb.get(COLLECTED) + 1)
                self.drive()
                return Status.SUCCESS
            self.drive(forward=s.push_speed)
            return Status.RUNNING
        blues = self.obs.blue
        if not blues:
            return Status.FAILURE
        ball = min(blues, key=lambda b: abs(math.atan2(b.y, b.x)))
        band = s.band_far_m if ball.x > s.far_m else s.band_near_m
        left = 0.0 if abs(ball.y) <= band else clamp(s.lateral_gain_per_m * ball.y,
                                                     s.max_lateral)
        if ball.x <= s.near_m and abs(ball.y) <= s.band_near_m:
            distance = ball.x - s.mouth_x_m + s.push_past_m
            self.push_until = self.now + distance / (s.push_speed * self.cal.forward_full_mps)
            self.bb.set(PUSHING, True)
            self.drive(forward=s.push_speed)
            self.feedback_message = f"push {distance:.2f} m"
            return Status.RUNNING
        speed = s.far_speed if ball.x > s.far_m else s.medium_speed
        if ball.x <= s.near_m:
            speed = 0.0  # close but off to the side: line up first
        self.drive(forward=speed, left=left)
        self.feedback_message = f"ball at ({ball.x:.2f}, {ball.y:+.2f})"
        return Status.RUNNING
