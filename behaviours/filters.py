"""The command filters: what adjusts the tree's command on its way to the wheels.

Not behaviours: the runner applies them after the tree, in the order
``trees.mission.command_filters`` gives, and never to STOP, so a STOP always reaches the
wheels. Each names the blackboard keys it reads and gets their values in a dict.
"""

from __future__ import annotations

import dataclasses
import math

from corral.behaviours.algorithms.lanes import nearest_in
from corral.behaviours.algorithms.limits import Limit, allowed, box
from corral.behaviours.algorithms.walls import corners, gap, walls
from corral.behaviours.blackboard import (
    DRIVE_GAINS,
    OBSERVATION,
    POSE,
    POSE_COV,
    RED_MEMORY,
    RELEASING,
    RESPONSE_ERROR,
    ROUTE,
    SENT,
    BlackboardValues,
)
from corral.behaviours.drive import DriveCalibration
from corral.behaviours.settings import ArenaSettings, AvoidSettings, MarginSettings, ReleaseSettings
from corral.perception.geometry import Point, Pose2, nearest_on_box
from corral.perception.observation import Observation
from corral.transport.codec import STOP, MotionCommand

BASKET_WALL = 0  # the basket's wall, first of algorithms.walls.walls()


class LimitFilter:
    """A filter that says what it keeps the body off as limits on the (forward, left) command.

    The runner gathers every filter's limits and solves them together
    (``algorithms/limits.py``), so no filter's correction carries the body into what another
    keeps it off. Called alone, a filter keeps its own limits.
    """

    name = ""
    reads: tuple[str, ...] = ()

    def limits(self, cmd: MotionCommand, values: BlackboardValues) -> list[Limit]:
        """The limits on ``cmd``'s (forward, left); ``values`` holds the keys in ``reads``."""
        raise NotImplementedError

    def __call__(self, cmd: MotionCommand, values: BlackboardValues) -> MotionCommand:
        """``cmd`` within this filter's limits alone."""
        return within(cmd, self.limits(cmd, values))[0]


def within(cmd: MotionCommand, limits: list[Limit]) -> tuple[MotionCommand, list[str]]:
    """``cmd`` at the nearest (forward, left) that keeps ``limits``, and who it broke.

    Each axis stays within full scale; the names are the filters whose limits the wanted
    command broke. STOP passes untouched.
    """
    if not limits or cmd == STOP:
        return cmd, []
    (forward, left), broken = allowed((cmd.forward, cmd.left), [*limits, *box("full scale")])
    if not broken:
        return cmd, []
    return dataclasses.replace(cmd, forward=forward, left=left), \
        [name for name in broken if name != "full scale"]


class SlowNearRed(LimitFilter):
    """Caps the forward speed near a red ball ahead of the path, braking as late as it can.

    A dodge that begins at ``trigger_m`` then has room to clear the ball, whatever the
    drive's true speed. The cap begins where the body, at the speed wanted or last sent,
    needs the way left to the trigger to come down to the cap (:meth:`brake_at_m`): a drive
    with more lag brakes sooner, one with less later, and none drives slowly for longer
    than its lag needs.
    """

    name = "Slow near red balls"
    reads = (RED_MEMORY, SENT, DRIVE_GAINS, RESPONSE_ERROR, ROUTE)

    def __init__(self, avoid: AvoidSettings, drive: DriveCalibration | None = None) -> None:
        """``drive``: the run-on it brakes by (None: none, the cap begins at the lead)."""
        self.avoid, self.cal = avoid, drive

    def brake_at_m(self, cmd: MotionCommand, values: BlackboardValues) -> float:
        """How far ahead a red ball begins the cap on ``cmd``, m.

        ``slow_lead_m`` before the dodge's trigger, plus the way the body needs to come
        down to the cap from the faster of ``cmd`` and the command last sent
        (``DriveCalibration.brake_m``: the loop's delay, the latency and the response, as
        learned), at the learned gain.
        """
        avoid, cal = self.avoid, self.cal
        if cal is None:
            return avoid.trigger_m + avoid.slow_lead_m
        sent: MotionCommand = values.get(SENT) or STOP
        gains: tuple[float, float, float] = values.get(DRIVE_GAINS) or (1.0, 1.0, 1.0)
        full = cal.forward_full_mps * gains[0]
        return avoid.trigger_m + avoid.slow_lead_m + cal.brake_m(
            max(0.0, cmd.forward, sent.forward) * full, avoid.slow_forward * full,
            values.get(RESPONSE_ERROR))

    def limits(self, cmd: MotionCommand, values: BlackboardValues) -> list[Limit]:
        """The forward speed at most ``slow_forward`` near a red ball ahead.

        Not on a route (``/mission/route`` with waypoints ahead): it was planned round the
        red balls with room for the pose's error, and no dodge begins while it is driven.
        """
        avoid = self.avoid
        route = values.get(ROUTE)
        if route is not None and route.points:
            return []
        reds: tuple[Point, ...] = values[RED_MEMORY] or ()
        if nearest_in(reds, avoid, avoid.slow_band_m, self.brake_at_m(cmd, values)) is None:
            return []
        return [Limit((1.0, 0.0), avoid.slow_forward, self.name)]


class KeepOffRed(LimitFilter):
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

    def limits(self, cmd: MotionCommand, values: BlackboardValues) -> list[Limit]:
        """No translation toward each red ball near the outline (``keep_off_m`` plus run-on)."""
        reds: tuple[Point, ...] = values[RED_MEMORY] or ()
        cal, out = self.cal, []
        run_on_s = 0.0 if cal is None else cal.run_on_s(values.get(RESPONSE_ERROR))
        for px, py in reds:
            qx, qy = nearest_on_box((px, py), self.half_length, self.half_width)
            distance = math.hypot(px - qx, py - qy)
            if distance == 0.0:
                continue
            nx, ny = (px - qx) / distance, (py - qy) / distance  # from the body to the ball
            speed = 0.0 if cal is None else \
                cmd.forward * cal.forward_full_mps * nx + cmd.left * cal.lateral_full_mps * ny
            if distance >= self.avoid.keep_off_m + max(0.0, speed) * run_on_s:
                continue  # the body would run on less than the gap after the motion stops
            out.append(Limit((nx, ny), 0.0, self.name))
        return out


class KeepOffWalls(LimitFilter):
    """Takes out the motion toward a wall within the margin, and eases the body away.

    The camera cannot see the walls, so this works from Localise's pose. A ball seen
    beyond a believed wall proves the pose wrong there, and that wall is not kept off.
    The margin a motion toward a wall must leave grows with its speed: the body runs on
    for the drive's run-on (``DriveCalibration.run_on_s``: the loop's delay, the latency and
    the response in effect) after the motion is taken out, so at any speed it stops
    ``wall_margin_m`` off the wall; and with the pose's σ toward the wall (``margins``).
    """

    name = "Keep off the walls"
    reads = (POSE, OBSERVATION, POSE_COV, RESPONSE_ERROR, RELEASING)

    def __init__(self, arena: ArenaSettings, drive: DriveCalibration,
                 margins: MarginSettings | None = None,
                 release: ReleaseSettings | None = None) -> None:
        """``margins``: the gap widens with the pose's σ toward each wall (None: the base gap).

        ``release``: while Release runs (``/mission/releasing``), the basket wall lets the
        body in to where Release lets the balls go.
        """
        self.arena, self.cal, self.margins, self.release = arena, drive, margins, release

    def limits(self, cmd: MotionCommand, values: BlackboardValues) -> list[Limit]:
        """No motion toward each near wall; inside the margin, a push away (soft)."""
        pose = values[POSE]
        if pose is None:
            return []
        arena, out = self.arena, []
        pose = Pose2(*pose)
        body = corners(pose, arena)
        obs = values.get(OBSERVATION)
        seen = [] if not isinstance(obs, Observation) else [
            ball.xy for ball in (*obs.blue, *obs.red, *obs.green)]
        run_on_s = self.cal.run_on_s(values.get(RESPONSE_ERROR))
        for k, wall in enumerate(walls(arena)):
            nx, ny, off = wall
            bx, by = Pose2(0.0, 0.0, pose.yaw).relative((nx, ny))  # the normal, body frame
            speed = -(cmd.forward * self.cal.forward_full_mps * bx +
                      cmd.left * self.cal.lateral_full_mps * by)  # toward the wall, m/s
            run_on = max(0.0, speed) * run_on_s
            near = gap(wall, body)
            margin = arena.wall_margin_m + (0.0 if self.margins is None else self.margins.extra(
                values.get(POSE_COV), (nx, ny)))
            if k == BASKET_WALL and values.get(RELEASING) and self.release is not None:
                margin = self.releasing(self.release, margin, run_on)
            if near >= margin + run_on:
                continue
            centre_gap = nx * pose.x + ny * pose.y - off
            if any(centre_gap + u * bx + v * by < -arena.seen_beyond_m for u, v in seen):
                continue  # a ball stands where the wall would be: the pose is wrong
            out.append(Limit((-bx, -by), 0.0, self.name))  # no motion toward the wall
            if near < margin:  # inside the margin itself: ease away, where there is room
                out.append(Limit((-bx, -by), -arena.push_off, self.name, hard=False))
        return out

    def releasing(self, release: ReleaseSettings, margin: float, run_on: float) -> float:
        """The basket wall's margin while Release pushes in to it.

        Release pushes in until the body's front is within ``front_within_m`` by the pose:
        the wall must not take that motion out first, whatever σ adds; never below the
        base margin.
        """
        reach = release.front_within_m - run_on - 0.01
        return min(margin, max(self.arena.wall_margin_m, reach))
