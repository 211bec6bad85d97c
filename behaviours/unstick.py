"""Unstick: no approach waits for ever.

Commanded motion that moves the body nowhere (a red ball or a wall that the command
filters keep it off, a wheel against an obstacle) ends in a recovery: step out the way that
is free (straight back first, else back and aside, else sideways, by the walls from the
pose and the red balls remembered), then try again; too many for one ball, and it is given
up. The way out is one the command filters let through, so a recovery is never held back.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from corral.behaviours.algorithms.walls import room
from corral.behaviours.base import MissionBehaviour
from corral.behaviours.blackboard import FINAL_LEFT, POSE, RED_MEMORY, SKIPPED, WANTED
from corral.behaviours.drive import DriveCalibration
from corral.behaviours.settings import ArenaSettings, ProgressSettings
from corral.perception.geometry import Point, Pose2, nearest_on_box, wrap

# Body-frame directions a recovery may take, the preferred first: back, back and aside, aside.
WAYS_OUT = ((-1.0, 0.0), (-math.sqrt(0.5), math.sqrt(0.5)), (-math.sqrt(0.5), -math.sqrt(0.5)),
            (0.0, 1.0), (0.0, -1.0))


def way_out(pose: Pose2 | None, reds: tuple[Point, ...], step_m: float,
            clear_m: float, a: ArenaSettings) -> tuple[float, float]:
    """The first way out that the walls and the red balls leave free, else the clearest.

    The first of WAYS_OUT along which a step of ``step_m`` stays inside the walls' margin
    (by the pose) and brings no red ball nearer the body's outline than ``clear_m`` (one
    already nearer, no nearer still): the way the command filters let through. When none
    does, the one that keeps most clear.
    """
    hl, hw = a.body_length_m / 2, a.body_width_m / 2

    def gap(p: Point) -> float:
        return math.dist(p, nearest_on_box(p, hl, hw))

    def clearance(d: tuple[float, float]) -> float:
        out = math.inf if pose is None else room(pose, d[0], d[1], a) - step_m
        for p in reds:
            floor = min(clear_m, gap(p))
            for k in (0.5, 1.0):  # half way and at the end of the step
                out = min(out, gap((p[0] - k * step_m * d[0], p[1] - k * step_m * d[1])) - floor)
        return out

    scores = [clearance(d) for d in WAYS_OUT]
    free = [d for d, c in zip(WAYS_OUT, scores, strict=True) if c >= -1e-9]
    return free[0] if free else WAYS_OUT[scores.index(max(scores))]


class Unstick(MissionBehaviour):
    """Steps the robot out when wanted motion makes no progress; gives a ball up in the end.

    FAILURE while the approach makes progress (the next branch acts); RUNNING while
    stepping out (:func:`way_out`) after ``window_s`` of wanted motion in which the pose
    moved less than ``progress_m`` and turned less than ``progress_deg``; at the end of a
    recovery FAILURE again, or, after ``max_recoveries`` for the ball of stage ``index``,
    SUCCESS with the stage given up (``/mission/skipped``). Toward the basket (``index``
    None) it never gives up, and it never interrupts the timed final approach
    (``/mission/final_left``): resumed, that would end short of the basket. The first
    child of its approach, so it watches every tick.
    """

    stage = "search"

    reads = (POSE, WANTED, SKIPPED, RED_MEMORY, FINAL_LEFT)
    writes = (SKIPPED,)

    def __init__(self, progress: ProgressSettings, *, tag: str, index: int | None,
                 drive: DriveCalibration, arena: ArenaSettings, clear_m: float) -> None:
        super().__init__(f"Unstick {tag}")
        self.progress, self.index, self.arena, self.clear_m = progress, index, arena, clear_m
        slowest = min(drive.forward_full_mps, drive.lateral_full_mps)
        self.step_m = progress.reverse * slowest * progress.recover_s
        self.anchor: tuple[float, Pose2] | None = None
        self.until: float | None = None
        self.way = WAYS_OUT[0]
        self.recoveries = 0

    def update(self) -> Status:
        """Watches for wanted motion without progress, and steps out when it finds it."""
        progress, now, pose = self.progress, self.now, self.bb.get(POSE)
        if self.until is not None:
            if now < self.until:
                self.drive(forward=progress.reverse * self.way[0],
                           left=progress.reverse * self.way[1])
                self.feedback_message = f"stuck: stepping out ({self.recoveries})"
                return Status.RUNNING
            self.until, self.anchor = None, None
            if self.index is not None and self.recoveries >= progress.max_recoveries:
                self.bb.set(SKIPPED, self.bb.get(SKIPPED) + 1)
                self.feedback_message = "given up: stuck"
                return Status.SUCCESS
            return Status.FAILURE
        w = self.bb.get(WANTED)
        wanting = abs(w.forward) + abs(w.left) > progress.min_command or \
            abs(w.turn) > progress.min_command
        if self.bb.get(FINAL_LEFT) is not None:  # the timed final approach: never interrupted
            wanting = False  # (a step out would leave the release short of the basket)
        if pose is None or not wanting or self.anchor is None or \
                math.dist(pose[:2], self.anchor[1][:2]) > progress.progress_m or \
                abs(wrap(pose[2] - self.anchor[1][2])) > math.radians(progress.progress_deg):
            self.anchor = None if pose is None or not wanting else (now, pose)
            return Status.FAILURE
        if now - self.anchor[0] < progress.window_s:
            return Status.FAILURE
        self.recoveries += 1
        self.until = now + progress.recover_s
        self.way = way_out(pose, self.bb.get(RED_MEMORY) or (), self.step_m, self.clear_m,
                           self.arena)
        self.drive(forward=progress.reverse * self.way[0], left=progress.reverse * self.way[1])
        self.feedback_message = f"stuck: stepping out ({self.recoveries})"
        return Status.RUNNING
