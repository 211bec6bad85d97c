"""The dodge's three strategies, each a behaviour, and what one dodge leaves for the next.

The AvoidRed subtree (behaviours.avoid_red) puts them in a Selector, each behind its guard:

- **lane dodge** (``SideOpen?`` then ``LaneDodge``): drive diagonally to the nearer free lane;
- **detour** (``DetourAllowed?`` then ``Detour``): both sides shut, drive to the corners of a
  grid way past the balls;
- **back out** (``BackOut``): reverse straight out, then choose again.

Their memory across activations is the stage's DodgeMemory in ``/mission/dodges``.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TypedDict, Unpack

from py_trees.common import Status

from corral.behaviours.algorithms.lanes import SHUT, detour, lane_dodge, lane_free
from corral.behaviours.algorithms.targets import target_point
from corral.behaviours.base import Condition, MissionBehaviour
from corral.behaviours.blackboard import DODGES, POSE, RED_MEMORY
from corral.behaviours.drive import DriveCalibration
from corral.behaviours.settings import ArenaSettings, AvoidSettings
from corral.perception.geometry import Point, Pose2


@dataclasses.dataclass(frozen=True)
class DodgeMemory:
    """What the last dodge at one stage leaves for the next."""

    blocked: float | None = None  # the side of the last dodge that ran out of time
    cleared: tuple[float, float] | None = None  # the side and time of the last that cleared
    backed_out: bool = False  # the last dodge was boxed in and found no detour to drive


class MemoryChange(TypedDict, total=False):
    """The fields of a DodgeMemory that one :meth:`DodgeStep.remember` changes."""

    blocked: float | None
    cleared: tuple[float, float] | None
    backed_out: bool


class DodgeStep(MissionBehaviour):
    """What the dodge's parts share: the stage's DodgeMemory on the blackboard."""

    stage = "dodge"

    reads: tuple[str, ...] = (DODGES,)

    def __init__(self, avoid: AvoidSettings, arena: ArenaSettings, tag: str, name: str) -> None:
        super().__init__(name)
        self.avoid, self.arena, self.tag = avoid, arena, tag

    @property
    def memory(self) -> DodgeMemory:
        """This stage's memory of its last dodge."""
        return self.bb.get(DODGES).get(self.tag, DodgeMemory())

    def remember(self, **change: Unpack[MemoryChange]) -> None:
        """Changes this stage's memory (a new dict: the blackboard's value is not mutated)."""
        self.bb.set(DODGES, {**self.bb.get(DODGES),
                             self.tag: dataclasses.replace(self.memory, **change)})

    def side_now(self) -> tuple[float, tuple[float, float]]:
        """The lane dodge's side (SHUT: boxed in) and profile, from the memory."""
        avoid, memory = self.avoid, self.memory
        keep = None if memory.cleared is None or self.now - memory.cleared[1] > \
            avoid.keep_side_s else memory.cleared[0]
        return lane_dodge(self.bb.get(RED_MEMORY), avoid, self.arena, self.bb.get(POSE),
                          memory.blocked, keep)


class SideOpen(DodgeStep, Condition):
    """SUCCESS when the lane dodge has a side open (walls, balls beside, the last try)."""

    reads = (RED_MEMORY, POSE, DODGES)

    def __init__(self, avoid: AvoidSettings, arena: ArenaSettings, tag: str) -> None:
        super().__init__(avoid, arena, tag, f"Side open {tag}?")

    def update(self) -> Status:
        """SUCCESS when :func:`lane_dodge` finds a side."""
        side = self.side_now()[0]
        self.feedback_message = "boxed in" if side == SHUT else \
            ("left" if side > 0 else "right") + " is open"
        return Status.FAILURE if side == SHUT else Status.SUCCESS


class LaneDodge(DodgeStep):
    """RUNNING while driving diagonally toward the open side; SUCCESS once the lane is free.

    The side and profile are chosen once, when it begins. While a red ball nearer than
    ``near_m`` is ahead on that side or in the lane the move is sideways only. After
    ``max_dodge_s`` it gives up (SUCCESS), and the next dodge goes the other way.
    """

    reads = (RED_MEMORY, POSE, DODGES)
    writes = (DODGES,)

    def __init__(self, avoid: AvoidSettings, arena: ArenaSettings, tag: str) -> None:
        super().__init__(avoid, arena, tag, f"Lane dodge {tag}")
        self.side, self.profile, self.since = SHUT, (0.0, 0.0), 0.0

    def initialise(self) -> None:
        """Chooses the side and the profile, and forgets the last blocked side."""
        self.side, self.profile = self.side_now()
        self.since = self.now
        self.remember(blocked=None, backed_out=False)

    def update(self) -> Status:
        """Drives toward the side until the lane is free or the time is up."""
        avoid, reds = self.avoid, self.bb.get(RED_MEMORY)
        if lane_free(reds, avoid):
            self.remember(cleared=(self.side, self.now))
            self.feedback_message = "lane free"
            return Status.SUCCESS
        if self.now - self.since >= avoid.max_dodge_s:
            self.remember(blocked=self.side)
            self.feedback_message = "out of time: the other side next"
            return Status.SUCCESS
        sweeping = any(0.0 < p[0] < avoid.near_m and self.side * p[1] > -avoid.band_m
                       for p in reds)
        self.drive(forward=0.0 if sweeping else self.profile[0],
                   left=self.side * self.profile[1])
        self.feedback_message = "dodge " + ("left" if self.side > 0 else "right")
        return Status.RUNNING


class DetourAllowed(DodgeStep, Condition):
    """SUCCESS when a boxed-in dodge may detour: on the way home, or after backing out.

    On the way to a blue ball a dodge boxed in backs out first: a detour there drives at
    the ball with the red one still in the lane. The next one, if boxed in again, detours.
    """

    def __init__(self, avoid: AvoidSettings, arena: ArenaSettings, tag: str,
                 goal: bool) -> None:
        super().__init__(avoid, arena, tag, f"Detour allowed {tag}?")
        self.goal = goal

    def update(self) -> Status:
        """SUCCESS on the way home, or when the last dodge here backed out."""
        allowed = self.goal or self.memory.backed_out
        self.feedback_message = "yes" if allowed else "back out first"
        return Status.SUCCESS if allowed else Status.FAILURE


class Detour(DodgeStep):
    """RUNNING while driving, at its heading, to the corners of a detour; FAILURE if none.

    The way is planned by :func:`detour` again from each corner reached, up to
    ``detour_corners``. SUCCESS when the lane is free, no way is left, or the time is up.
    """

    reads = (RED_MEMORY, POSE, DODGES)
    writes = (DODGES,)

    def __init__(self, avoid: AvoidSettings, drive: DriveCalibration, arena: ArenaSettings,
                 corridor_m: float, goal_reach_m: float | None, tag: str) -> None:
        super().__init__(avoid, arena, tag, f"Detour {tag}")
        self.cal = drive
        self.corridor_m, self.goal_reach_m = corridor_m, goal_reach_m
        self.side, self.profile, self.since, self.limit = SHUT, (0.0, 0.0), 0.0, 0.0
        self.corner: Point | None = None  # the corner, world frame
        self.move: Point = (0.0, 0.0)  # ... and as it was seen from where the move began
        self.turns = 0  # corners passed

    def plan(self, reds: tuple[Point, ...], pose: Pose2 | None) -> bool:
        """Aims the move at the next corner of the way; False when there is none."""
        avoid, goal = self.avoid, self.goal_reach_m is not None
        target = target_point(self.obs, goal, self.corridor_m)
        reach = avoid.detour_reach_m if self.goal_reach_m is None else self.goal_reach_m
        if target is None or pose is None:
            return False
        pose = Pose2(*pose)
        corner = detour(reds, target, reach, avoid, self.arena, pose)
        if corner is None:
            return False
        self.profile = self.cal.toward(*corner, avoid.detour_speed)
        self.side = math.copysign(1.0, self.profile[1])
        self.corner, self.move = pose.apply(corner), corner
        speed = math.hypot(*self.cal.motion(*self.profile, 0.0, 1.0)[:2])
        self.limit = self.now - self.since + \
            max(avoid.max_dodge_s, 2.0 * math.hypot(*corner) / speed)
        return True

    def initialise(self) -> None:
        """Plans the first corner, and forgets the last blocked side."""
        self.since, self.corner, self.turns, self.side = self.now, None, 0, SHUT
        planned = self.plan(self.bb.get(RED_MEMORY), self.bb.get(POSE))
        self.remember(blocked=None, backed_out=not planned)

    def update(self) -> Status:
        """Drives to the corner; at it, plans the next one from there."""
        avoid, reds, pose = self.avoid, self.bb.get(RED_MEMORY), self.bb.get(POSE)
        if self.corner is None:
            self.feedback_message = "no way round"
            return Status.FAILURE
        ahead = None if pose is None else Pose2(*pose).relative(self.corner)
        if ahead is not None and ahead[0] * self.move[0] + ahead[1] * self.move[1] <= 0.0:
            self.turns += 1  # at the corner: on to the next one of the way, from here
            ahead = self.move if self.turns < avoid.detour_corners and self.plan(reds, pose) \
                else None  # the new corner, as plan() saw it from here
        if lane_free(reds, avoid) or ahead is None:
            self.remember(cleared=(self.side, self.now))
            self.feedback_message = "lane free" if ahead is not None else "way's end"
            return Status.SUCCESS
        if self.now - self.since >= self.limit:
            self.remember(blocked=self.side)
            self.feedback_message = "out of time"
            return Status.SUCCESS
        self.drive(forward=self.profile[0], left=self.profile[1])
        self.feedback_message = f"detour to ({ahead[0]:+.2f}, {ahead[1]:+.2f})"
        return Status.RUNNING


class BackOut(DodgeStep):
    """RUNNING while reversing straight out; SUCCESS once the lane is free or time is up.

    RUNNING while reversing straight out; SUCCESS once the lane is free or after
    ``max_reverse_s``, when the next dodge chooses again.
    """

    reads = (RED_MEMORY, DODGES)
    writes = (DODGES,)

    def __init__(self, avoid: AvoidSettings, arena: ArenaSettings, tag: str) -> None:
        super().__init__(avoid, arena, tag, f"Back out {tag}")
        self.since = 0.0

    def initialise(self) -> None:
        """Starts the clock, and forgets the last blocked side."""
        self.since = self.now
        self.remember(blocked=None, backed_out=True)

    def update(self) -> Status:
        """Reverses until the lane is free or the time is up."""
        if lane_free(self.bb.get(RED_MEMORY), self.avoid):
            self.remember(cleared=None)
            self.feedback_message = "lane free"
            return Status.SUCCESS
        if self.now - self.since >= self.avoid.max_reverse_s:
            self.feedback_message = "out of time"
            return Status.SUCCESS
        self.drive(forward=-self.avoid.reverse)
        self.feedback_message = "back out"
        return Status.RUNNING
