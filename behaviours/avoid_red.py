"""AvoidRed: a dodge away from a red ball in the path, then a turn back to the target.

The subtree is a memory Sequence under SuccessIsFailure, so once turned back the next
branch acts: *Red in path?*, then the dodge, a Selector of three guarded strategies
(behaviours.dodge: lane dodge, detour, back out) so that ``corral tree --status``, the
tick log and ``run.mcap`` show which one ran, then *Turn back*, whose turn goes into
``/mission/heading_correction`` so the next rough angle makes up for it.
"""

from __future__ import annotations

import math

import py_trees
from py_trees.common import Status
from py_trees.composites import Selector, Sequence
from py_trees.decorators import SuccessIsFailure

from corral.behaviours.algorithms.lanes import nearest_in
from corral.behaviours.algorithms.targets import pick_target, target_bearing
from corral.behaviours.base import Condition, MissionBehaviour
from corral.behaviours.blackboard import HEADING_CORRECTION, PUSHING, RED_MEMORY, SENT
from corral.behaviours.dodge import BackOut, Detour, DetourAllowed, LaneDodge, SideOpen
from corral.behaviours.drive import DriveCalibration
from corral.behaviours.settings import ArenaSettings, AvoidSettings


class RedInPath(Condition):
    """SUCCESS when a red ball blocks the path while the robot drives; else FAILURE.

    Never during the forced push or a turn on the spot (which sweeps red balls through
    the band without driving at them). A red ball more than ``past_target_m`` beyond the
    blue ball tracked is not in the path: the push stops short of it. On the way home
    (``goal``) nor is one beyond the green balls: the basket wall stands behind them.
    """

    reads = (PUSHING, RED_MEMORY, SENT)

    def __init__(self, avoid: AvoidSettings, name: str, corridor_m: float | None = None,
                 goal: bool = False) -> None:
        super().__init__(name)
        self.avoid, self.corridor_m, self.goal = avoid, corridor_m, goal

    def reach(self) -> float:
        """How far ahead a red ball can be in the path, m."""
        avoid, obs = self.avoid, self.obs
        if obs is None:
            return avoid.trigger_m
        if self.goal:
            return min([avoid.trigger_m, *(b.x for b in obs.green)])
        target = None if self.corridor_m is None else pick_target(obs.blue, self.corridor_m)
        return avoid.trigger_m if target is None else \
            min(avoid.trigger_m, target.x + avoid.past_target_m)

    def update(self) -> Status:
        """SUCCESS when a red ball lies within ``band_m`` of the path, within reach."""
        avoid, sent = self.avoid, self.bb.get(SENT)
        if self.bb.get(PUSHING) or (sent.forward <= 0.0 and sent.left == 0.0):
            self.feedback_message = "not driving at anything"
            return Status.FAILURE
        red = nearest_in(self.bb.get(RED_MEMORY), avoid, avoid.band_m, self.reach())
        self.feedback_message = "clear" if red is None else \
            f"red ball at ({red[0]:+.2f}, {red[1]:+.2f})"
        return Status.FAILURE if red is None else Status.SUCCESS


class TurnBack(MissionBehaviour):
    """RUNNING while turning on the spot back to the target; SUCCESS when facing it.

    Also SUCCESS when the target is not in view, when a red ball is within reach of the
    turning corners (``sweep_clear_m``), or after ``max_turn_back_s``. What it turned,
    also when halted, goes into ``/mission/heading_correction``.
    """

    stage = "dodge"

    reads = (HEADING_CORRECTION, RED_MEMORY)
    writes = (HEADING_CORRECTION,)

    def __init__(self, avoid: AvoidSettings, drive: DriveCalibration, corridor_m: float,
                 goal: bool, name: str, sweep_clear_m: float) -> None:
        """``sweep_clear_m``: a turn on the spot sweeps a red ball this near the centre."""
        super().__init__(name)
        self.avoid, self.cal, self.corridor_m, self.goal = avoid, drive, corridor_m, goal
        self.sweep_clear_m = sweep_clear_m
        self.since = self.last = self.turned = self.turn_dir = 0.0

    def initialise(self) -> None:
        """Starts counting the turn."""
        self.since = self.last = self.now
        self.turned = self.turn_dir = 0.0

    def terminate(self, new_status: Status) -> None:
        """Records the turn made, once, however often it is stopped."""
        self.bb.set(HEADING_CORRECTION, self.bb.get(HEADING_CORRECTION) - self.turned)
        self.turned = self.turn_dir = 0.0

    def update(self) -> Status:
        """Turns toward the target until facing it, or a reason to stop."""
        avoid, now = self.avoid, self.now
        self.turned += self.turn_dir * self.cal.turn_rate(avoid.turn_speed) * (now - self.last)
        self.last = now
        bearing = target_bearing(self.obs, self.goal, self.corridor_m)
        swept = any(math.hypot(*p) < self.sweep_clear_m for p in self.bb.get(RED_MEMORY))
        if bearing is None or abs(bearing) <= math.radians(avoid.turn_back_deg) or swept or \
                now - self.since > avoid.max_turn_back_s:
            self.feedback_message = "facing it" if bearing is not None else "target not seen"
            return Status.SUCCESS
        self.turn_dir = math.copysign(1.0, bearing)
        self.drive(turn=self.turn_dir * avoid.turn_speed)
        self.feedback_message = f"turn back {math.degrees(bearing):+.0f}°"
        return Status.RUNNING


def avoid_red(avoid: AvoidSettings, drive: DriveCalibration, arena: ArenaSettings, *,
              corridor_m: float, tag: str, goal_reach_m: float | None = None
              ) -> py_trees.behaviour.Behaviour:
    """The AvoidRed subtree: FAILURE when no red ball blocks the path or once dodged.

    RUNNING while dodging and turning back. ``goal_reach_m``: on the way home, how near
    the middle of the green balls the detour may end.
    """
    goal = goal_reach_m is not None
    strategies = Selector(f"Dodge {tag}", memory=True, children=[
        Sequence(f"Lane {tag}", memory=True, children=[
            SideOpen(avoid, arena, tag), LaneDodge(avoid, arena, tag)]),
        Sequence(f"Way round {tag}", memory=True, children=[
            DetourAllowed(avoid, arena, tag, goal),
            Detour(avoid, drive, arena, corridor_m, goal_reach_m, tag)]),
        BackOut(avoid, arena, tag)])
    steps = Sequence(f"Dodge red {tag}", memory=True, children=[
        RedInPath(avoid, f"Red in path {tag}?", None if goal else corridor_m, goal),
        strategies,
        TurnBack(avoid, drive, corridor_m, goal, f"Turn back {tag}",
                 sweep_clear_m=arena.sweep_clear_m)])
    return SuccessIsFailure(f"AvoidRed {tag}", steps)
