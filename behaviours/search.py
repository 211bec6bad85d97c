"""SearchBlue and SearchGoal: turn toward the planned side until the target shows up."""

from __future__ import annotations

import math

from py_trees.common import Status

from behaviours.base import MissionBehaviour
from behaviours.blackboard import HEADING_CORRECTION, PLAN, SKIPPED
from behaviours.config import DriveCalibration, SearchSettings


class Search(MissionBehaviour):
    """Turns on the spot; what it turns is recorded as heading correction. The branch
    before it (tracking) takes over as soon as the target is seen."""

    reads = (PLAN, HEADING_CORRECTION)
    writes = (HEADING_CORRECTION,)

    def __init__(self, name: str, s: SearchSettings, drive: DriveCalibration,
                 index: int | None) -> None:
        super().__init__(name)
        self.s, self.cal, self.index = s, drive, index
        self.turned, self.last, self.direction = 0.0, 0.0, 1.0

    def initialise(self) -> None:
        """Turning toward the planned side. ``turned`` is kept over interruptions (a dodge,
        a glimpse of a ball that went away), so a search does give up in the end."""
        plan = self.bb.get(PLAN)
        i = len(plan.order) if self.index is None else self.index
        angle = plan.angles[i] if plan is not None and i < len(plan.angles) else 0.0
        self.direction = -1.0 if angle < 0 else 1.0
        self.last = self.now

    def speed(self) -> float:
        return self.s.turn_speed

    def step(self) -> bool:
        """Turn one tick; False once the whole search has been turned."""
        speed = self.speed()
        dt = self.now - self.last
        self.last = self.now
        self.turned += self.cal.turn_rate(speed) * dt
        self.bb.set(HEADING_CORRECTION, self.bb.get(HEADING_CORRECTION)
                    - self.direction * self.cal.turn_rate(speed) * dt)
        if self.turned >= math.radians(self.s.give_up_deg):
            self.drive()
            return False
        self.drive(turn=self.direction * speed)
        self.feedback_message = f"searched {math.degrees(self.turned):.0f}°"
        return True


class SearchBlue(Search):
    """SUCCESS after a full search with nothing found: the stage is given up (``/mission/
    skipped``) and the mission goes on without that ball."""

    reads = (*Search.reads, SKIPPED)
    writes = (*Search.writes, SKIPPED)

    def __init__(self, index: int, s: SearchSettings, drive: DriveCalibration) -> None:
        super().__init__(f"SearchBlue {index + 1}", s, drive, index)

    def update(self) -> Status:
        if self.step():
            return Status.RUNNING
        self.bb.set(SKIPPED, self.bb.get(SKIPPED) + 1)
        return Status.SUCCESS


class SearchGoal(Search):
    """Slows down after ``slow_after_deg`` without a green ball; FAILURE after a full search."""

    def __init__(self, s: SearchSettings, drive: DriveCalibration) -> None:
        super().__init__("SearchGoal", s, drive, None)

    def speed(self) -> float:
        slow = self.turned >= math.radians(self.s.slow_after_deg)
        return self.s.slow_speed if slow else self.s.turn_speed

    def update(self) -> Status:
        return Status.RUNNING if self.step() else Status.FAILURE
