"""Unstick: no approach waits for ever. Commanded motion that moves the body nowhere (a red
ball or a wall that the command filters keep it off, a wheel against an obstacle) ends in
a recovery: back straight out, then try again; too many for one ball, and it is given up."""

from __future__ import annotations

import math

from py_trees.common import Status

from behaviours.base import MissionBehaviour
from behaviours.blackboard import POSE, SKIPPED, WANTED
from behaviours.config import ProgressSettings
from perception.geometry import wrap


class Unstick(MissionBehaviour):
    """FAILURE while the approach makes progress (the next branch acts); RUNNING while
    backing out after ``window_s`` of wanted motion in which the pose moved less than
    ``progress_m`` and turned less than ``progress_deg``; at the end of a recovery FAILURE
    again, or, after ``max_recoveries`` for the ball of stage ``index``, SUCCESS with the
    stage given up (``/mission/skipped``). Toward the basket (``index`` None) it never gives
    up. The first child of its approach, so it watches every tick."""

    reads = (POSE, WANTED, SKIPPED)
    writes = (SKIPPED,)

    def __init__(self, s: ProgressSettings, tag: str, index: int | None) -> None:
        super().__init__(f"Unstick {tag}")
        self.s, self.index = s, index
        self.anchor: tuple[float, tuple[float, float, float]] | None = None
        self.until: float | None = None
        self.recoveries = 0

    def update(self) -> Status:
        s, now, pose = self.s, self.now, self.bb.get(POSE)
        if self.until is not None:
            if now < self.until:
                self.drive(forward=-s.reverse)
                return Status.RUNNING
            self.until, self.anchor = None, None
            if self.index is not None and self.recoveries >= s.max_recoveries:
                self.bb.set(SKIPPED, self.bb.get(SKIPPED) + 1)
                self.feedback_message = "given up: stuck"
                return Status.SUCCESS
            return Status.FAILURE
        w = self.bb.get(WANTED)
        wanting = abs(w.forward) + abs(w.left) > s.min_command or abs(w.turn) > s.min_command
        if pose is None or not wanting or self.anchor is None or \
                math.dist(pose[:2], self.anchor[1][:2]) > s.progress_m or \
                abs(wrap(pose[2] - self.anchor[1][2])) > math.radians(s.progress_deg):
            self.anchor = None if pose is None or not wanting else (now, pose)
            return Status.FAILURE
        if now - self.anchor[0] < s.window_s:
            return Status.FAILURE
        self.recoveries += 1
        self.until = now + s.recover_s
        self.drive(forward=-s.reverse)
        self.feedback_message = f"stuck: backing out ({self.recoveries})"
        return Status.RUNNING
