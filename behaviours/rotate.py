"""RotateRoughAngle: the rough turn toward the next stop, closed on the corrected heading."""

from __future__ import annotations

import math

from py_trees.common import Status

from corral.behaviours.algorithms.balls import on_floor
from corral.behaviours.base import MissionBehaviour
from corral.behaviours.blackboard import (
    BALLS,
    DRIVE_GAINS,
    HEADING_CORRECTION,
    PLAN,
    POSE,
    RED_MEMORY,
    RESPONSE_ERROR,
    TAKEN,
    TURN_DONE,
    WHEELS,
)
from corral.behaviours.drive import DriveCalibration, Odometry
from corral.behaviours.plan import planned_left, planned_target
from corral.behaviours.settings import ArenaSettings, RotateSettings
from corral.perception.geometry import IDENTITY, Point, Pose2, bearing, segment_distance, wrap
from corral.transport.codec import MotionCommand

HOME = -1


SLOWEST = 0.3
"""The slowest a rough turn goes, near its end, as a share of ``rotate.speed``: it slows over
the last three ticks' worth of turn, and ends within one tick of it."""


class RotateRoughAngle(MissionBehaviour):
    """Turns until Localise's heading reaches the rough angle's end.

    The end heading is fixed when the turn first starts: the first turn is the plan's (from
    the known start, with its nudge); later ones face the bearing, from the landmark-
    corrected pose, of where the survey saw the stop's ball (toward home, of the basket),
    so what dodges and searches turned needs no bookkeeping; a stage with no surveyed ball
    turns the plan's angle and ``/mission/heading_correction`` (which it then clears). The
    turn is closed on the landmark-corrected heading, so a drive that turns more or less
    than its calibration says still ends where it should. The end is kept in
    ``/mission/turn_done``, so a turn halted by the safety guard resumes, not restarts; a
    turn that takes far longer than it should (a heading that never settles) ends anyway.
    While it turns, the body also moves straight toward the aim (:meth:`translation`), as
    an omnidirectional drive can, when that way is clear.
    """

    stage = "rough turns"

    reads = (PLAN, HEADING_CORRECTION, TURN_DONE, POSE, DRIVE_GAINS, TAKEN, RED_MEMORY, BALLS,
             RESPONSE_ERROR, WHEELS)
    writes = (HEADING_CORRECTION, TURN_DONE)

    def __init__(self, index: int, rotate: RotateSettings, drive: DriveCalibration,
                 arena: ArenaSettings, basket: tuple[float, float] = (0.0, 0.0),
                 start: Pose2 = IDENTITY) -> None:
        """``arena``: the body, whose turn on the spot sweeps ``arena.sweep_clear_m``."""
        super().__init__("Rotate home" if index == HOME else f"Rotate to ball {index + 1}")
        self.index, self.rotate, self.basket, self.start = index, rotate, basket, start
        self.sweep_clear_m = arena.sweep_clear_m
        self.rate = drive.turn_rate(rotate.speed)
        self.cal = drive
        self.turning = 0.0  # the turn command sent last tick, fraction
        self.wheels = Odometry(drive)  # its own commands' wheels, where Localise has none
        self.ticked_at: float | None = None  # the clock at the last update
        self.end, self.deadline = 0.0, 0.0
        self.aim: Point | None = None  # where the body moves toward while it turns, world

    def initialise(self) -> None:
        """Aims the turn, or resumes one a halt interrupted."""
        self.turning, self.wheels, self.ticked_at = 0.0, Odometry(self.cal, self.now), None
        done = dict(self.bb.get(TURN_DONE))
        yaw = self.bb.get(POSE)[2]
        self.aim = self.aim_point()
        if self.name in done:
            self.end, left_s = done[self.name]
        else:
            plan = self.bb.get(PLAN)
            if self.aim is not None and self.index != 0:  # from where the robot is, not the plan
                angle = wrap(bearing(self.bb.get(POSE)[:2], self.aim) - yaw)
            else:
                planned = plan.angles[self.index] if self.index < len(plan.order) else 0.0
                angle = planned + self.bb.get(HEADING_CORRECTION)
            self.end = yaw + angle
            self.bb.set(HEADING_CORRECTION, 0.0)
            gain = self.bb.get(DRIVE_GAINS)[2]
            left_s = self.rotate.patience * abs(angle) / (self.rate * gain) + 1.0
            if abs(angle) < math.radians(self.rotate.tolerance_deg):
                left_s = 0.0
        self.deadline = self.now + left_s

    def aim_point(self) -> Point | None:
        """The stop this turn faces, world frame: the basket, or the stage's surveyed ball."""
        if self.index == HOME:
            return self.basket
        return planned_target(self.bb.get(PLAN), self.index, self.start, self.bb.get(TAKEN),
                              self.bb.get(BALLS))

    def translation(self) -> tuple[float, float]:
        """The (forward, left) command that moves the body toward the aim as it turns.

        Straight along the line to the aim, at ``translate_speed`` on the larger axis,
        until ``translate_standoff_m`` from it, for the turns ``translate`` names, once the
        aim is within ``translate_within_deg`` of the heading. None when a red ball or another
        planned blue ball is within ``translate_clear_m`` of the line to the aim (the camera
        may not look that way: the memory and the survey do): the approach then needs room
        to dodge.
        """
        rotate, pose = self.rotate, self.bb.get(POSE)
        wanted = rotate.translate == "home" and self.index == HOME
        if self.aim is None or pose is None or rotate.translate_speed <= 0.0 or not wanted:
            return (0.0, 0.0)
        here = Pose2(*pose)
        x, y = here.relative(self.aim)
        length = math.hypot(x, y)
        travel = length - rotate.translate_standoff_m
        if travel <= 0.0:
            return (0.0, 0.0)
        ux, uy = x / length, y / length
        if abs(math.atan2(y, x)) > math.radians(rotate.translate_within_deg):
            return (0.0, 0.0)  # the body does not back toward what the camera has not faced
        if any(segment_distance(p, (0.0, 0.0), (x, y)) < rotate.translate_clear_m
               for p in (*self.bb.get(RED_MEMORY), *self.other_blue(here))):
            return (0.0, 0.0)
        scale = rotate.translate_speed / max(abs(ux), abs(uy))
        return (ux * scale, uy * scale)

    def other_blue(self, here: Pose2) -> list[Point]:
        """The blue balls on the floor but the one it turns to, robot frame.

        The model's (without one, the planned balls not taken in); the one it turns to is
        the one within ``translate_clear_m`` of the aim.
        """
        balls = self.bb.get(BALLS)
        world = [b.xy for b in on_floor(balls, "blue")] if balls else \
            planned_left(self.bb.get(PLAN), self.start, self.bb.get(TAKEN))
        return [here.relative(p) for p in world
                if self.aim is None or math.dist(p, self.aim) > self.rotate.translate_clear_m]

    def step_away(self) -> tuple[float, float]:
        """The (forward, left) command off the nearest ball the turning corners would sweep.

        A red ball, or a blue one it is not turning to, within ``arena.sweep_clear_m`` of the
        centre: the body steps straight away from it as it turns ((0, 0): none near).
        """
        pose = self.bb.get(POSE)
        if pose is None:
            return (0.0, 0.0)
        near = [p for p in (*self.bb.get(RED_MEMORY), *self.other_blue(Pose2(*pose)))
                if 0.0 < math.hypot(*p) < self.sweep_clear_m]
        if not near:
            return (0.0, 0.0)
        x, y = min(near, key=lambda p: math.hypot(*p))
        d = math.hypot(x, y)
        return (-self.rotate.sweep_speed * x / d, -self.rotate.sweep_speed * y / d)

    def coast(self) -> float:
        """How far (rad) the body turns on if its turn command stops now.

        The commands on their way reach the wheels after the latency, and the wheels slow
        with their response in effect (calibrated, plus the error the pose filter learned).
        From the wheels as Localise has them (``/mission/wheels``: what is in flight from
        before this turn too); without Localise, from its own commands since it began.
        """
        response = self.cal.response_s(self.bb.get(RESPONSE_ERROR))
        gains = self.bb.get(DRIVE_GAINS)
        wheels = self.bb.get(WHEELS)
        if wheels is None:
            wheels = self.wheels
            wheels(self.now, MotionCommand(turn=self.turning), gains, response)
        return wheels.coast(gains, response)[2]

    def update(self) -> Status:
        """Turns until the heading it will coast to faces the aim, or out of time.

        It ends within the tolerance, and no farther from the aim than one tick of its
        slowest turn: ended at the tolerance's edge, any error of the wheels' model would
        leave the heading outside it.
        """
        pose = self.bb.get(POSE)
        if self.aim is not None and self.index != 0:  # aimed from where the body is now: a
            self.end = pose[2] + wrap(bearing(pose[:2], self.aim) - pose[2])  # turn that
        remaining = wrap(self.end - pose[2])  # translates sees the aim's bearing move
        ahead = remaining - self.coast()  # what is left once the body has coasted
        gain = self.bb.get(DRIVE_GAINS)[2]
        tick = self.rate * gain * (0.0 if self.ticked_at is None else self.now - self.ticked_at)
        self.ticked_at = self.now  # one tick's turn at full speed, rad (from the clock)
        tolerance = min(math.radians(self.rotate.tolerance_deg), SLOWEST * tick)
        finished = abs(ahead) <= tolerance or self.now >= self.deadline
        done = dict(self.bb.get(TURN_DONE))  # a finished turn resumes as finished
        done[self.name] = (self.end, 0.0 if finished else self.deadline - self.now)
        self.bb.set(TURN_DONE, done)
        if finished:
            self.turning = 0.0
            self.feedback_message = "facing the aim" if self.now < self.deadline else "time up"
            return Status.SUCCESS
        speed = self.rotate.speed * min(1.0, max(SLOWEST, abs(ahead) / max(tick * 3, 1e-6)))
        if ahead * remaining < 0:  # it would coast past the aim: let it coast
            speed = 0.0
        forward, left = self.translation()
        if (forward, left) == (0.0, 0.0):
            forward, left = self.step_away()
        self.turning = math.copysign(speed, remaining)
        self.drive(forward=forward, left=left, turn=self.turning)
        self.feedback_message = f"{math.degrees(remaining):+.0f}° to go"
        return Status.RUNNING
