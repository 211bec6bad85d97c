"""BackOff: step away from a target believed too near for the camera to see."""

from __future__ import annotations

import math

from py_trees.common import Status

from corral.behaviours.base import MissionBehaviour
from corral.behaviours.blackboard import BALLS, PLAN, POSE, TAKEN
from corral.behaviours.search import believed
from corral.behaviours.settings import SearchSettings
from corral.perception.geometry import Point, Pose2, to_frame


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

    reads = (PLAN, POSE, TAKEN, BALLS)

    def __init__(self, index: int | None, search: SearchSettings, start: Pose2,
                 basket: Point = (0.0, 0.0)) -> None:
        super().__init__("Back off the basket" if index is None else f"Back off ball {index + 1}")
        self.index, self.search, self.start, self.basket = index, search, start, basket
        self.spent, self.last = 0.0, 0.0

    def target(self, pose: Pose2) -> Point | None:
        """Where the target is believed to be, robot frame, or None."""
        if self.index is None:
            return to_frame(self.basket, pose[:2], pose[2])
        return believed(self.bb.get(PLAN), self.index, self.start, pose, self.bb.get(TAKEN),
                        self.bb.get(BALLS))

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
        if ball is None or reach >= search.back_within_m or reach == 0.0 or \
                self.spent > search.back_max_s:
            return Status.FAILURE
        self.drive(forward=-search.back_speed * ball[0] / reach,
                   left=-search.back_speed * ball[1] / reach)
        self.feedback_message = f"ball believed {reach:.2f} m away"
        return Status.RUNNING
