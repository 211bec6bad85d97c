"""SearchBlue and SearchGoal: find a target that is out of view.

They turn toward the target's side until it shows up (BackOff, in back_off.py, first steps
away from a ball believed too near for the camera to see). SearchBlue gives its ball up;
SearchGoal never gives up: it moves to look from farther off.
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
    """Turns for the green balls, slowing down; after a full turn, moves to look from afar.

    Never FAILURE: a search that turned ``give_up_deg`` without a green ball (the pose is off,
    or the balls are hidden from here) drives to the next vantage point in front of the
    basket, facing it, where the green balls should be in view, and searches again there.
    The mission goes on with what it holds; only a real fault ends it.
    """

    def __init__(self, search: SearchSettings, drive: DriveCalibration,
                 basket: Point = (0.05, 0.0)) -> None:
        """``basket``: the middle of the two green balls, world frame."""
        super().__init__("SearchGoal", search, drive, None)
        self.basket, self.moves = basket, 0
        self.vantage: Point | None = None  # where it is moving to look from, world frame

    def speed(self) -> float:
        """The turn command: slower once it has turned ``slow_after_deg``."""
        slow = self.turned >= math.radians(self.search.slow_after_deg)
        return self.search.slow_speed if slow else self.search.turn_speed

    def move(self, pose: Pose2) -> bool:
        """Drives toward the vantage point, turning to face the basket; False once there."""
        search = self.search
        rel = pose.relative(self.vantage)  # type: ignore[arg-type]
        ahead = pose.relative(self.basket)
        if math.hypot(*rel) <= search.vantage_reach_m:
            return False
        forward, left = self.cal.toward(rel[0], rel[1], search.vantage_speed)
        turn = max(-search.turn_speed, min(search.turn_speed, math.atan2(ahead[1], ahead[0])))
        self.drive(forward=forward, left=left, turn=turn)
        self.feedback_message = f"to look from ({self.vantage[0]:.1f}, {self.vantage[1]:+.1f})"
        return True

    def update(self) -> Status:
        """Turns, slowing down; after a full search, moves to a vantage point and turns again."""
        pose = self.bb.get(POSE)
        if self.vantage is not None and pose is not None and self.move(Pose2(*pose)):
            return Status.RUNNING
        if self.vantage is not None:  # there: search again from here
            self.vantage, self.turned, self.last = None, 0.0, self.now
        if self.step():
            return Status.RUNNING
        ranges = self.search.vantage_m
        self.vantage = (self.basket[0] + ranges[self.moves % len(ranges)], self.basket[1])
        self.moves += 1
        return Status.RUNNING
