"""RememberRed: red balls stay known after they leave the camera's view.

The camera sees the floor only from about 0.55 m ahead of the robot's centre, so a red ball
next to the path vanishes just when it matters. Each tick this behaviour moves the
remembered balls by the motion the last command asked for (the drive calibration and the
learned gains), drops those where the camera would see them now but does not, and adds what
it sees. Red balls of the survey never move, so where the landmark-corrected pose puts them
fills what neither the view nor the memory holds (one never seen since the start, or one
the memory lost)."""

from __future__ import annotations

import math

from py_trees.common import Status

from behaviours.base import MissionBehaviour, Odometry
from behaviours.blackboard import (
    CLOCK,
    DRIVE_GAINS,
    LANDMARKS,
    OBSERVATION,
    POSE,
    RAW_OBSERVATION,
    RED_MEMORY,
    SENT,
)
from behaviours.config import DriveCalibration, MemorySettings
from perception.confirm import Confirmer, ConfirmSettings
from perception.geometry import Point, to_frame


class RememberRed(MissionBehaviour):
    """Always SUCCESS; writes ``/perception/red_memory``."""

    reads = (SENT, RED_MEMORY, DRIVE_GAINS, POSE, LANDMARKS)
    writes = (RED_MEMORY,)

    def __init__(self, s: MemorySettings, drive: DriveCalibration,
                 name: str = "Remember red balls") -> None:
        super().__init__(name)
        self.s, self.odometry = s, Odometry(drive)
        self.last_frame: int | None = None

    def visible(self, x: float, y: float) -> bool:
        s = self.s
        return s.visible_from_m <= x <= s.visible_to_m and \
            abs(math.atan2(y, x)) <= math.radians(s.half_fov_deg)

    def surveyed(self) -> list[Point]:
        """The survey's red balls where the pose puts them, near enough to matter."""
        pose = self.bb.get(POSE)
        if pose is None:
            return []
        at = [to_frame((x, y), pose[:2], pose[2])
              for colour, x, y in self.bb.get(LANDMARKS) if colour == "red"]
        return [p for p in at if math.hypot(*p) <= self.s.forget_m]

    def update(self) -> Status:
        s = self.s
        dx, dy, dyaw = self.odometry(self.bb.get(CLOCK), self.bb.get(SENT),
                                     self.bb.get(DRIVE_GAINS))
        moved = [to_frame(p, (dx, dy), dyaw) for p in self.bb.get(RED_MEMORY)]
        obs = self.obs
        if obs is None or obs.frame == self.last_frame:  # no new frame: only move them
            self.bb.set(RED_MEMORY, tuple(p for p in moved if math.hypot(*p) <= s.forget_m))
            return Status.SUCCESS
        self.last_frame = obs.frame
        seen = [b.xy for b in obs.red]
        kept = [p for p in moved if not self.visible(*p) and math.hypot(*p) <= s.forget_m
                and all(math.dist(p, q) > s.match_m for q in seen)]
        known = seen + kept
        filled = [p for p in self.surveyed() if not self.visible(*p)
                  and all(math.dist(p, q) > s.landmark_match_m for q in known)]
        self.bb.set(RED_MEMORY, tuple(known + filled))
        return Status.SUCCESS


class ConfirmBalls(MissionBehaviour):
    """Always SUCCESS; on each new frame writes ``/perception/observation``: the balls seen
    in enough frames running (perception.confirm). Without a new frame the last one stays,
    with its stamp, so the safety guard sees its age."""

    reads = (RAW_OBSERVATION, SENT)
    writes = (OBSERVATION,)

    def __init__(self, s: ConfirmSettings, drive: DriveCalibration,
                 name: str = "Confirm balls") -> None:
        super().__init__(name)
        self.confirmer, self.odometry = Confirmer(s), Odometry(drive)
        self.last_frame: int | None = None
        self.moved = (0.0, 0.0, 0.0)

    def update(self) -> Status:
        dx, dy, dyaw = self.odometry(self.bb.get(CLOCK), self.bb.get(SENT))
        mx, my, myaw = self.moved  # summed since the last frame, in the last frame's axes
        c, s = math.cos(myaw), math.sin(myaw)
        self.moved = (mx + c * dx - s * dy, my + s * dx + c * dy, myaw + dyaw)
        raw = self.bb.get(RAW_OBSERVATION)
        if raw is not None and raw.frame != self.last_frame:
            self.last_frame = raw.frame
            self.bb.set(OBSERVATION, self.confirmer.update(raw, self.moved))
            self.moved = (0.0, 0.0, 0.0)
        return Status.SUCCESS
