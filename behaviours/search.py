"""SearchBlue, SearchGoal and BackOff: find a target that is out of view.

SearchBlue and SearchGoal: turn toward the target's side until it shows up; BackOff
first steps away from a ball believed too near for the camera to see.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from corral.behaviours.base import MissionBehaviour
from corral.behaviours.blackboard import HEADING_CORRECTION, PLAN, POSE, SKIPPED, TAKEN
from corral.behaviours.config import DriveCalibration, SearchSettings
from corral.behaviours.plan import planned_target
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


class BackOff(MissionBehaviour):
    """RUNNING while stepping away from a target believed too near for the camera to see.

    RUNNING while stepping straight away from stage ``index``'s ball (``index`` None: the
    middle of the basket's green balls), which the pose puts nearer than ``back_within_m``
    (the camera sees the floor only from about half a metre ahead, so a turn on the spot
    there never finds it); FAILURE when it is farther, or not known, or ``back_max_s`` of
    backing off is spent on it (a wall in the way): the search then turns. Only acts when
    its target is not in view (tracking or aligning comes first).
    """

    stage = "search"

    reads = (PLAN, POSE, TAKEN)

    def __init__(self, index: int | None, search: SearchSettings, start: Pose2,
                 basket: Point = (0.0, 0.0)) -> None:
        super().__init__("Back off the basket" if index is None else f"Back off ball {index + 1}")
        self.index, self.search, self.start, self.basket = index, search, start, basket
        self.spent, self.last = 0.0, 0.0

    def target(self, pose: Pose2) -> Point | None:
        """Where the target is believed to be, robot frame, or None."""
        if self.index is None:
            return to_frame(self.basket, pose[:2], pose[2])
        return believed(self.bb.get(PLAN), self.index, self.start, pose, self.bb.get(TAKEN))

    def initialise(self) -> None:
        """Starts counting the time spent backing off."""
        self.last = self.now  # ``spent`` is kept: the backing off per ball is bounded

    def update(self) -> Status:
        """Steps away from a target too near to be seen; FAILURE once far enough."""
        search, now = self.search, self.now
        self.spent += now - self.last
        self.last = now
        pose = self.bb.get(POSE)
        ball = None if pose is None else self.target(pose)
        reach = math.inf if ball is None else math.hypot(*ball)
        if reach >= search.back_within_m or reach == 0.0 or self.spent > search.back_max_s:
            return Status.FAILURE
        self.drive(forward=-search.back_speed * ball[0] / reach,
                   left=-search.back_speed * ball[1] / reach)
        self.feedback_message = f"ball believed {reach:.2f} m away"
        return Status.RUNNING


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
