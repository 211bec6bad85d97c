"""The data-gathering memories: ConfirmBalls (what the decisions see) and RememberRed.

ConfirmBalls passes on only balls matched in enough recent frames (perception.confirm), a
late frame's moved by the body's motion since its capture.

RememberRed: red balls stay known after they leave the camera's view. The camera sees the
floor only from about 0.55 m ahead of the robot's centre, so a red ball next to the path
vanishes just when it matters. The balls are remembered in the world
frame, placed by Localise's pose when seen, and handed out where the pose puts them now:
red balls do not move, and the pose is corrected by landmarks where the commands alone
drift. Each frame drops those the camera would see but does not, and adds what it sees.
One seen in fewer than ``trust_frames`` frames is forgotten ``doubt_s`` after it was last
seen (a false blob confirmed just before the blind zone is never seen again to be
dropped). Red balls of the survey never move, so where the pose puts them
fills what neither the view nor the memory holds (one never seen since the start, or one
the memory lost).
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque

from py_trees.common import Status

from corral.behaviours.base import MissionBehaviour, Odometry
from corral.behaviours.blackboard import (
    LANDMARKS,
    OBSERVATION,
    POSE,
    RAW_OBSERVATION,
    RED_MEMORY,
    SENT,
)
from corral.behaviours.settings import DriveCalibration, MemorySettings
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


def in_view(memory: MemorySettings, p: Point) -> bool:
    """True when the camera sees the floor at robot-frame point ``p``."""
    return memory.visible_from_m <= p[0] <= memory.visible_to_m and \
        abs(math.atan2(p[1], p[0])) <= math.radians(memory.half_fov_deg)


class RememberRed(MissionBehaviour):
    """Always SUCCESS; writes ``/perception/red_memory``."""

    commands = False  # gathers data (or plans): never moves the robot
    reads = (POSE, LANDMARKS)
    writes = (RED_MEMORY,)

    def __init__(self, memory: MemorySettings, name: str = "Remember red balls") -> None:
        super().__init__(name)
        self.memory = memory
        self.last_frame: int | None = None
        # remembered red balls: where (world frame), in how many frames seen, when last seen
        self.world: list[tuple[Point, int, float]] = []

    def surveyed(self, pose: Pose2) -> list[Point]:
        """The survey's red balls where ``pose`` puts them, near enough to matter."""
        at = [pose.relative((x, y))
              for colour, x, y in self.bb.get(LANDMARKS) if colour == "red"]
        return [p for p in at if math.hypot(*p) <= self.memory.forget_m]

    def update(self) -> Status:
        """Updates the red balls remembered, from the new frame and the pose."""
        memory, pose, now = self.memory, self.bb.get(POSE), self.now
        if pose is None:
            self.feedback_message = "no pose yet"
            return Status.SUCCESS
        obs = self.obs
        if obs is not None and obs.frame != self.last_frame:
            self.last_frame = obs.frame
            here = [(pose.relative(p), n, t) for p, n, t in self.world]
            seen = []
            for ball in obs.red:  # a ball seen again keeps its count of frames
                near = [n for p, n, _ in here if math.dist(p, ball.xy) <= memory.match_m]
                seen.append((ball.xy, max(near, default=0) + 1, now))
            kept = [(p, n, t) for p, n, t in here
                    if not in_view(memory, p) and math.hypot(*p) <= memory.forget_m
                    and (n >= memory.trust_frames or now - t <= memory.doubt_s)
                    and all(math.dist(p, q) > memory.match_m for q, _, _ in seen)]
            known = seen + kept
            filled = [(p, memory.trust_frames, now) for p in self.surveyed(pose)
                      if not in_view(memory, p)
                      and all(math.dist(p, q) > memory.landmark_match_m for q, _, _ in known)]
            self.world = [(pose.apply(p), n, t) for p, n, t in known + filled]
        here_now = [pose.relative(p) for p, _, _ in self.world]
        self.bb.set(RED_MEMORY, tuple(p for p in here_now if math.hypot(*p) <= memory.forget_m))
        self.feedback_message = f"{len(self.bb.get(RED_MEMORY))} red balls near"
        return Status.SUCCESS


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
