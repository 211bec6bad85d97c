"""The command filters: what adjusts the tree's command on its way to the wheels.

Not behaviours: the runner applies them after the tree, in the order
``trees.mission.command_filters`` gives, and never to STOP, so a STOP always reaches the
wheels. Each names the blackboard keys it reads and gets their values in a dict.
"""

from __future__ import annotations

import dataclasses
import math

from corral.behaviours.algorithms.lanes import nearest_in
from corral.behaviours.algorithms.walls import corners, gap, walls
from corral.behaviours.base import clamp
from corral.behaviours.blackboard import OBSERVATION, POSE, POSE_COV, RED_MEMORY, RESPONSE_ERROR
from corral.behaviours.settings import (
    ArenaSettings,
    AvoidSettings,
    DriveCalibration,
    MarginSettings,
)
from corral.perception.geometry import Point, Pose2, nearest_on_box
from corral.perception.observation import Observation
from corral.transport.codec import MotionCommand


class SlowNearRed:
    """Caps the forward speed near a red ball ahead of the path.

    A dodge that begins there then has room to clear the ball, whatever the drive's true
    speed.
    """

    name = "Slow near red balls"
    reads = (RED_MEMORY,)

    def __init__(self, avoid: AvoidSettings) -> None:
        self.avoid = avoid

    def __call__(self, cmd: MotionCommand, values: dict[str, object]) -> MotionCommand:
        """``cmd`` with its forward speed capped at ``slow_forward`` near a red ball."""
        avoid = self.avoid
        reds: tuple[Point, ...] = values[RED_MEMORY] or ()  # type: ignore[assignment]
        if cmd.forward <= avoid.slow_forward or \
                nearest_in(reds, avoid, avoid.slow_band_m, avoid.slow_within_m) is None:
            return cmd
        return dataclasses.replace(cmd, forward=avoid.slow_forward)


class KeepOffRed:
    """Takes out the translation toward a red ball that is already near the body.

    "Near" is the ball's centre within ``keep_off_m`` of the body's outline (the margin
    includes the ball's radius), plus how far the body runs on toward it after the motion is
    taken out (its speed toward the ball × the drive's latency and response). What it does
    not do, on purpose:

    - turns pass unfiltered: the turning behaviours keep their own clearance
      (``sweep_clear_m``), and a turn held back would leave a search turning for ever;
    - a ball whose centre lies inside the body box is skipped: it is already under the
      roller, so no direction is "toward" it.

    Whatever a behaviour wants (a sideways correction, a dodge, backing off), the body
    does not go on into a red ball; the rest of the motion stays.
    """

    name = "Keep off red balls"
    reads = (RED_MEMORY, RESPONSE_ERROR)

    def __init__(self, avoid: AvoidSettings, arena: ArenaSettings,
                 drive: DriveCalibration | None = None) -> None:
        """``drive``: the gap grows by the drive's run-on at the speed toward the ball."""
        self.avoid, self.cal = avoid, drive
        self.half_length, self.half_width = arena.body_length_m / 2, arena.body_width_m / 2

    def __call__(self, cmd: MotionCommand, values: dict[str, object]) -> MotionCommand:
        """``cmd`` less its translation toward each red ball near the outline."""
        reds: tuple[Point, ...] = values[RED_MEMORY] or ()  # type: ignore[assignment]
        forward, left = cmd.forward, cmd.left
        cal = self.cal
        run_on_s = 0.0 if cal is None else cal.run_on_s(values.get(RESPONSE_ERROR))
        for px, py in reds:
            qx, qy = nearest_on_box((px, py), self.half_length, self.half_width)
            distance = math.hypot(px - qx, py - qy)
            if distance == 0.0:
                continue
            nx, ny = (px - qx) / distance, (py - qy) / distance  # from the body to the ball
            speed = 0.0 if cal is None else \
                forward * cal.forward_full_mps * nx + left * cal.lateral_full_mps * ny
            if distance >= self.avoid.keep_off_m + max(0.0, speed) * run_on_s:
                continue  # the body would run on less than the gap after the motion stops
            toward = forward * nx + left * ny
            if toward > 0.0:
                forward, left = forward - toward * nx, left - toward * ny
        if (forward, left) == (cmd.forward, cmd.left):
            return cmd
        return dataclasses.replace(cmd, forward=forward, left=left)


class KeepOffWalls:
    """Takes out the motion toward a wall within the margin, and eases the body away.

    The camera cannot see the walls, so this works from Localise's pose. A ball seen
    beyond a believed wall proves the pose wrong there, and that wall is not kept off.
    The margin a motion toward a wall must leave grows with its speed: the body runs on
    for the drive's run-on (``DriveCalibration.run_on_s``: the loop's delay, the latency and
    the response in effect) after the motion is taken out, so at any speed it stops
    ``wall_margin_m`` off the wall; and with the pose's σ toward the wall (``margins``).
    """

    name = "Keep off the walls"
    reads = (POSE, OBSERVATION, POSE_COV, RESPONSE_ERROR)

    def __init__(self, arena: ArenaSettings, drive: DriveCalibration,
                 margins: MarginSettings | None = None) -> None:
        """``margins``: the gap widens with the pose's σ toward each wall (None: the base gap)."""
        self.arena, self.cal, self.margins = arena, drive, margins

    def __call__(self, cmd: MotionCommand, values: dict[str, object]) -> MotionCommand:
        """``cmd`` with the motion toward each near wall taken out, plus a push away."""
        pose = values[POSE]
        if pose is None:
            return cmd
        arena = self.arena
        pose = Pose2(*pose)  # type: ignore[misc]
        body = corners(pose, arena)
        obs = values.get(OBSERVATION)
        seen = [] if not isinstance(obs, Observation) else [
            ball.xy for ball in (*obs.blue, *obs.red, *obs.green)]
        forward, left = cmd.forward, cmd.left
        for wall in walls(arena):
            nx, ny, off = wall
            bx, by = Pose2(0.0, 0.0, pose.yaw).relative((nx, ny))  # the normal, body frame
            speed = -(forward * self.cal.forward_full_mps * bx +
                      left * self.cal.lateral_full_mps * by)  # toward the wall, m/s
            run_on = max(0.0, speed) * self.cal.run_on_s(values.get(RESPONSE_ERROR))
            near = gap(wall, body)
            margin = arena.wall_margin_m + (0.0 if self.margins is None else self.margins.extra(
                values.get(POSE_COV), (nx, ny)))  # type: ignore[arg-type]
            if near >= margin + run_on:
                continue
            centre_gap = nx * pose.x + ny * pose.y - off
            if any(centre_gap + u * bx + v * by < -arena.seen_beyond_m for u, v in seen):
                continue  # a ball stands where the wall would be: the pose is wrong
            toward = forward * bx + left * by
            if toward < 0:  # take out the motion toward the wall
                forward, left = forward - toward * bx, left - toward * by
            if near < margin:  # inside the margin itself: ease away
                forward, left = forward + arena.push_off * bx, left + arena.push_off * by
        if (forward, left) == (cmd.forward, cmd.left):
            return cmd
        return MotionCommand(clamp(forward, 1.0), clamp(left, 1.0), cmd.turn, cmd.roller,
                             cmd.lift)
