"""SearchBlue and SearchGoal: find a target that is out of view.

They turn toward the target's side until it shows up (BackOff, in back_off.py, first steps
away from a ball believed too near for the camera to see).
"""

from __future__ import annotations

import math

from py_trees.common import Status

from corral.behaviours.base import MissionBehaviour
from corral.behaviours.blackboard import HEADING_CORRECTION, PLAN, POSE, SKIPPED, TAKEN
from corral.behaviours.plan import planned_target
from corral.behaviours.settings import DriveCalibration, SearchSettings
from corral.perception.geometry import IDENTITY, Point, Pose2, to_frame


def believed(plan: object, stage: int, start: Pose2, pose: Pose2,
             taken: tuple[int, ...]) -> Point | None:
    """Where the pose puts stage ``stage``'s surveyed ball, robot frame.

    Where the pose puts stage ``stage``'s surveyed ball (see :func:`planned_target`), in
    the robot frame.
    """
    target = planned_target(plan, stage, start, taken)
    return None if target is None else to_frame(target, pose[:2], pose[2])


class Search(MissionBehaviour):
    """Turns on the spot toward the target's side; the turn counts as heading correction.

    Turns on the spot; what it turns is recorded as heading correction. The branch
    before it (tracking) takes over as soon as the target is seen.
    """

    stage = "search"

    reads = (PLAN, HEADING_CORRECTION, POSE, TAKEN)
    writes = (HEADING_CORRECTION,)

    def __init__(self, name: str, search: SearchSettings, drive: DriveCalibration,
                 index: int | None, start: Pose2 = IDENTITY) -> None:
        super().__init__(name)
        self.search, self.cal, self.index, self.start = search, drive, index, start
        self.turned, self.last, self.direction = 0.0, 0.0, 1.0

    def initialise(self) -> None:
        """Turning toward the side where the pose puts the surveyed ball, else the planned side.

        ``turned`` is kept over interruptions (a dodge, a glimpse of a ball that went away),
        so a search does give up in the end.
        """
        plan = self.bb.get(PLAN)
        i = len(plan.order) if self.index is None else self.index
        angle = plan.angles[i] if plan is not None and i < len(plan.angles) else 0.0
        if self.index is not None and self.bb.get(POSE) is not None:
            ball = believed(plan, i, self.start, self.bb.get(POSE), self.bb.get(TAKEN))
            angle = angle if ball is None else math.atan2(ball[1], ball[0])
        self.direction = -1.0 if angle < 0 else 1.0
        self.last = self.now

    def speed(self) -> float:
        """The turn command, fraction of full scale."""
        return self.search.turn_speed

    def step(self) -> bool:
        """Turn one tick; False once the whole search has been turned."""
        speed = self.speed()
        dt = self.now - self.last
        self.last = self.now
        self.turned += self.cal.turn_rate(speed) * dt
        self.bb.set(HEADING_CORRECTION, self.bb.get(HEADING_CORRECTION)
                    - self.direction * self.cal.turn_rate(speed) * dt)
        if self.turned >= math.radians(self.search.give_up_deg):
            self.drive()
            return False
        self.drive(turn=self.direction * speed)
        self.feedback_message = f"searched {math.degrees(self.turned):.0f}°"
        return True


class SearchBlue(Search):
    """Searches for stage ``index``'s ball; SUCCESS, with the stage given up, if none shows.

    SUCCESS after a full search with nothing found: the stage is given up (``/mission/
    skipped``) and the mission goes on without that ball.
    """

    reads = (*Search.reads, SKIPPED)
    writes = (*Search.writes, SKIPPED)

    def __init__(self, index: int, search: SearchSettings, drive: DriveCalibration,
                 start: Pose2 = IDENTITY) -> None:
        super().__init__(f"SearchBlue {index + 1}", search, drive, index=index, start=start)

    def update(self) -> Status:
        """Turns until the ball shows, or gives the stage up after a full turn."""
        if self.step():
            return Status.RUNNING
        self.bb.set(SKIPPED, self.bb.get(SKIPPED) + 1)
        return Status.SUCCESS


class SearchGoal(Search):
    """Slows down after ``slow_after_deg`` without a green ball; FAILURE after a full search."""

    def __init__(self, search: SearchSettings, drive: DriveCalibration) -> None:
        super().__init__("SearchGoal", search, drive, None)

    def speed(self) -> float:
        """The turn command: slower once it has turned ``slow_after_deg``."""
        slow = self.turned >= math.radians(self.search.slow_after_deg)
        return self.search.slow_speed if slow else self.search.turn_speed

    def update(self) -> Status:
        """Turns, slowing down; FAILURE after a full search (the tree tries again)."""
        return Status.RUNNING if self.step() else Status.FAILURE
