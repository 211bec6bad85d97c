"""What the decisions see: ConfirmBalls, and where the camera sees the floor.

ConfirmBalls passes on only balls matched in enough recent frames (perception.confirm), a
late frame's moved by the body's motion since its capture.

in_view: where the camera surely sees a ball on the floor (the ball model drops one it
should see and does not).
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque

from py_trees.common import Status

from corral.behaviours.base import MissionBehaviour
from corral.behaviours.blackboard import (
    OBSERVATION,
    RAW_OBSERVATION,
    SENT,
)
from corral.behaviours.drive import DriveCalibration, Odometry
from corral.behaviours.settings import MemorySettings
from corral.perception.confirm import Confirmer, ConfirmSettings
from corral.perception.geometry import IDENTITY, Point, Pose2
from corral.perception.observation import Ball, Observation


def since_capture(obs: Observation, motion: Pose2) -> Observation:
    """``obs`` with its balls where they stand now, after the body made ``motion``.

    ``motion`` is the body's motion since the frame was captured, in the axes it began
    in: a late frame steers by where the balls are, not where they were.
    """
    if motion == IDENTITY:
        return obs

    def moved(balls: tuple[Ball, ...]) -> tuple[Ball, ...]:
        return tuple(dataclasses.replace(ball, x=p[0], y=p[1]) for ball in balls
                     for p in (motion.relative(ball.xy),))
    return dataclasses.replace(obs, blue=moved(obs.blue), red=moved(obs.red),
                               green=moved(obs.green))


def _in_sector(p: Point, from_m: float, to_m: float, half_fov_deg: float) -> bool:
    """True when robot-frame point ``p`` is ``from_m`` to ``to_m`` ahead, within the bearing."""
    return from_m <= p[0] <= to_m and abs(math.atan2(p[1], p[0])) <= math.radians(half_fov_deg)


def in_view(memory: MemorySettings, p: Point) -> bool:
    """True when the camera sees the floor at robot-frame point ``p``."""
    return _in_sector(p, memory.visible_from_m, memory.visible_to_m, memory.half_fov_deg)


class ConfirmBalls(MissionBehaviour):
    """Always SUCCESS; writes the balls confirmed over frames, moved to where they are now.

    Always SUCCESS; on each new frame writes ``/perception/observation``: the balls seen
    in enough frames (perception.confirm), moved by the body's own motion since the
    frame's capture (a camera delivers late). Without a new frame the last one stays, with
    its stamps, so the safety guard sees its age.
    """

    HISTORY_S = 0.6  # the motion of this long is kept, for frames this late

    commands = False  # gathers data (or plans): never moves the robot
    reads = (RAW_OBSERVATION, SENT)
    writes = (OBSERVATION,)

    def __init__(self, confirm: ConfirmSettings, drive: DriveCalibration,
                 name: str = "Confirm balls") -> None:
        super().__init__(name)
        self.confirmer, self.odometry = Confirmer(confirm), Odometry(drive)
        self.last_frame: int | None = None
        self.moved = IDENTITY
        self.steps: deque[tuple[float, Pose2]] = deque()  # (tick time, the motion up to it)

    def update(self) -> Status:
        """Confirms the new frame's balls and moves them to where they stand now."""
        now = self.now
        step = Pose2(*self.odometry(now, self.bb.get(SENT)))
        self.moved = self.moved.compose(step)  # since the last frame, in its axes
        self.steps.append((now, step))
        while self.steps and self.steps[0][0] < now - self.HISTORY_S:
            self.steps.popleft()
        raw = self.bb.get(RAW_OBSERVATION)
        if raw is not None and raw.frame != self.last_frame:
            self.last_frame = raw.frame
            since = IDENTITY
            for t, step in self.steps:
                if t > raw.stamp + 1e-9:
                    since = since.compose(step)
            self.feedback_message = f"frame {raw.frame}, {now - raw.stamp:.2f} s after capture"
            self.bb.set(OBSERVATION, self.confirmer.update(since_capture(raw, since),
                                                           self.moved))
            self.moved = IDENTITY
        return Status.SUCCESS


def looks_at(rel: Point, from_m: float, half_fov_deg: float) -> bool:
    """True when a place ``rel`` (robot frame) on the floor is in view: ahead, far enough."""
    return _in_sector(rel, from_m, math.inf, half_fov_deg)


@dataclasses.dataclass
class Watch:
    """How many frames a place was looked at: each new frame counted once (a look's count)."""

    frames: int = 0
    last_frame: int = -1

    def see(self, looking: bool, obs: Observation | None) -> int:
        """Counts this tick's frame if it is new and the place is in view; the count so far."""
        if looking and obs is not None and obs.frame != self.last_frame:
            self.frames += 1
        self.last_frame = -1 if obs is None else obs.frame
        return self.frames
