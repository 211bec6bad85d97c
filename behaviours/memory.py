"""RememberRed: red balls stay known after they leave the camera's view.

The camera sees the floor only from about 0.55 m ahead of the robot's centre, so a red ball
next to the path vanishes just when it matters. Each tick this behaviour moves the
remembered balls by the motion the last command asked for (the drive calibration), drops
those where the camera would see them now but does not, and adds what it sees."""

from __future__ import annotations

import math

from py_trees.common import Status

from behaviours.base import MissionBehaviour, Odometry
from behaviours.blackboard import CLOCK, OBSERVATION, RAW_OBSERVATION, RED_MEMORY, SENT
from behaviours.config import DriveCalibration, MemorySettings
from perception.confirm import Confirmer, ConfirmSettings


class RememberRed(MissionBehaviour):
    """Always SUCCESS; writes ``/perception/red_memory``."""

    reads = (SENT, RED_MEMORY)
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

    def update(self) -> Status:
        dx, dy, dyaw = self.odometry(self.bb.get(CLOCK), self.bb.get(SENT))
        c, sn = math.cos(dyaw), math.sin(dyaw)
        moved = [(c * (x - dx) + sn * (y - dy), -sn * (x - dx) + c * (y - dy))
                 for x, y in self.bb.get(RED_MEMORY)]
        obs = self.obs
        if obs is None or obs.frame == self.last_frame:  # no new frame: only move them
            self.bb.set(RED_MEMORY, tuple(p for p in moved if math.hypot(*p) <= self.s.forget_m))
            return Status.SUCCESS
        self.last_frame = obs.frame
        seen = [b.xy for b in obs.red]
        kept = [p for p in moved if not self.visible(*p) and math.hypot(*p) <= self.s.forget_m
                and all(math.dist(p, q) > self.s.match_m for q in seen)]
        self.bb.set(RED_MEMORY, tuple(seen + kept))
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
