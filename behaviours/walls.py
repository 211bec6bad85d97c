"""DeadReckon and KeepOffWalls: the camera cannot see the walls, so the robot keeps its pose
from the commands it sent since the known start (a behaviour of the data-gathering branch),
and no command drives the body into a wall (a filter the runner applies after the tree)."""

from __future__ import annotations

import math

from py_trees.common import Status

from behaviours.base import MissionBehaviour, clamp
from behaviours.blackboard import CLOCK, POSE, SENT
from behaviours.config import ArenaSettings, DriveCalibration
from transport.codec import MotionCommand


class DeadReckon(MissionBehaviour):
    """Always SUCCESS; writes ``/mission/pose`` (world frame, as calibrated)."""

    reads = (SENT, POSE)
    writes = (POSE,)

    def __init__(self, a: ArenaSettings, drive: DriveCalibration,
                 name: str = "Dead reckoning") -> None:
        super().__init__(name)
        self.a, self.cal = a, drive
        self.last: float | None = None

    def update(self) -> Status:
        now = self.bb.get(CLOCK)
        pose = self.bb.get(POSE) or (self.a.start_x_m, self.a.start_y_m,
                                     math.radians(self.a.start_yaw_deg))
        dt = 0.0 if self.last is None else now - self.last
        self.last = now
        cmd = self.bb.get(SENT)
        x, y, yaw = pose
        dx, dy, dyaw = self.cal.motion(cmd.forward, cmd.left, cmd.turn, dt)
        c, s = math.cos(yaw + dyaw / 2), math.sin(yaw + dyaw / 2)  # at mid-turn
        self.bb.set(POSE, (x + c * dx - s * dy, y + s * dx + c * dy, yaw + dyaw))
        return Status.SUCCESS


class KeepOffWalls:
    """A command filter, applied by the runner after the tree: when the body is within the
    margin of a wall, the part of the motion toward it is taken out and the body is eased
    away. The runner never passes STOP through it, so a STOP always reaches the wheels."""

    name = "Keep off the walls"
    reads = (POSE,)

    def __init__(self, a: ArenaSettings) -> None:
        self.a = a

    def __call__(self, cmd: MotionCommand, values: dict[str, object]) -> MotionCommand:
        pose = values[POSE]
        if pose is None:
            return cmd
        a = self.a
        x, y, yaw = pose  # type: ignore[misc]
        c, s = math.cos(yaw), math.sin(yaw)
        hl, hw = a.body_length_m / 2, a.body_width_m / 2
        corners = [(x + c * u - s * v, y + s * u + c * v) for u in (-hl, hl) for v in (-hw, hw)]
        walls = ((1.0, 0.0, 0.0), (-1.0, 0.0, -a.length_m), (0.0, 1.0, -a.width_m / 2),
                 (0.0, -1.0, -a.width_m / 2))  # inside where nx·x + ny·y >= offset
        f, left = cmd.forward, cmd.left
        for nx, ny, off in walls:
            gap = min(nx * px + ny * py - off for px, py in corners)
            if gap >= a.wall_margin_m:
                continue
            bx, by = c * nx + s * ny, -s * nx + c * ny  # the wall's normal, body frame
            toward = f * bx + left * by
            if toward < 0:  # take out the motion toward the wall
                f, left = f - toward * bx, left - toward * by
            f, left = f + a.push_off * bx, left + a.push_off * by  # and ease away
        if (f, left) == (cmd.forward, cmd.left):
            return cmd
        return MotionCommand(clamp(f, 1.0), clamp(left, 1.0), cmd.turn, cmd.roller, cmd.lift)
