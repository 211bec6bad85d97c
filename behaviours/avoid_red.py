"""AvoidRed: a diagonal dodge away from a red ball in the path, then a turn back to the
target; the turn is recorded so the next rough angle makes up for it.

Three behaviours in a memory Sequence: the condition "is a red ball in the path?", the
dodge, and the turn back. The Sequence sits under a SuccessIsFailure decorator, so once the
turn back is done the next branch (tracking, or the approach to the basket) acts."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import py_trees
from py_trees.common import Status
from py_trees.composites import Sequence
from py_trees.decorators import SuccessIsFailure

from behaviours import walls
from behaviours.base import MissionBehaviour
from behaviours.blackboard import HEADING_CORRECTION, POSE, PUSHING, RED_MEMORY, SENT
from behaviours.config import ArenaSettings, AvoidSettings, DriveCalibration
from behaviours.track_blue import pick_target
from perception.geometry import Point, from_frame, grid_path, line_free, nearest_on_box, to_frame
from perception.observation import Observation
from transport.codec import MotionCommand


def target_point(obs: Observation | None, goal: bool, corridor_m: float) -> Point | None:
    """Where what the robot is heading for is seen: TrackBlue's target, or the middle of
    the green balls on the way home."""
    if obs is None:
        return None
    if goal:
        if not obs.green:
            return None
        return (sum(b.x for b in obs.green) / len(obs.green),
                sum(b.y for b in obs.green) / len(obs.green))
    ball = pick_target(obs.blue, corridor_m)
    return None if ball is None else ball.xy


def target_bearing(obs: Observation | None, goal: bool, corridor_m: float) -> float | None:
    """Bearing of what the robot is heading for (:func:`target_point`)."""
    p = target_point(obs, goal, corridor_m)
    return None if p is None else math.atan2(p[1], p[0])


def nearest_in(reds: tuple[Point, ...], s: AvoidSettings, band_m: float,
               ahead_m: float | None = None) -> Point | None:
    """The nearest red ball, seen or remembered, within ``band_m`` of the path ahead, nearer
    than ``ahead_m`` (default ``trigger_m``) or not yet ``behind_m`` behind: ``band_m``
    triggers a dodge, ``clear_m`` ends it, ``slow_band_m`` slows the approach."""
    reach = s.trigger_m if ahead_m is None else ahead_m
    ahead = [p for p in reds if abs(p[1]) < band_m and -s.behind_m < p[0] < reach]
    return min(ahead, key=lambda p: p[0], default=None)


def half_width(p: Point, s: AvoidSettings) -> float:
    """How far aside a red ball must be to leave the lane free: ``clear_m`` ahead of the
    body, ``flank_m`` (the body's half width, a ball's radius and a margin) beside it, where
    driving on cannot bring the body any nearer."""
    return s.flank_m if p[0] < s.alongside_m else s.clear_m


def lane_free(reds: tuple[Point, ...], s: AvoidSettings) -> bool:
    """No red ball ahead or beside lies within its :func:`half_width` of the lane."""
    return all(abs(p[1]) >= half_width(p, s) for p in reds
               if -s.behind_m < p[0] < s.trigger_m)


def lane_shift(reds: tuple[Point, ...], side: float, s: AvoidSettings) -> tuple[float, bool]:
    """How far toward ``side`` (+1 left) the body must move for its lane to pass every red
    ball ahead by ``clear_m``, m; and whether that move sweeps across the front of a red
    ball nearer than ``near_m`` (the body would meet it unless it moves sideways only)."""
    ahead = [(side * p[1], half_width(p, s)) for p in reds if -s.behind_m < p[0] < s.trigger_m]
    shift, moved = 0.0, True
    while moved:  # each ball in the way pushes the lane past it; the shift only grows
        moved = False
        for q, half in ahead:
            if abs(q - shift) < half and q + half > shift:
                shift, moved = q + half, True
    crosses = any(0.0 < p[0] < s.near_m and -s.band_m < side * p[1] < shift
                  for p in reds)
    return shift, crosses


def beside(reds: tuple[Point, ...], side: float, shift: float, s: AvoidSettings) -> bool:
    """A red ball alongside the body (not yet ``alongside_m`` ahead of the centre) lies in
    the sideways sweep toward ``side``: that move would meet it with the body's flank."""
    return any(-s.behind_m < p[0] < s.alongside_m and -s.band_m < side * p[1] < shift
               for p in reds)


def choose_side(reds: tuple[Point, ...], red: Point, s: AvoidSettings,
                room: dict[float, float], blocked: float | None,
                keep: float | None = None) -> float:
    """The side with the shorter way to a free lane, counting a sweep across a near red
    ball's front as ``cross_cost_m`` more, and a side the walls (``room``: how far the body
    can move each way), a red ball beside the body in the way, or the last blocked dodge
    shut; +1 is left, 0 when both are shut. On a tie, away from the ball. ``keep``, the side
    of a dodge just done, is kept while it is open (each turn back to the target puts a
    red ball on the line to it back in the lane: dodging it the other way each time went
    left, right, left for a minute)."""
    def cost(side: float) -> float:
        shift, crosses = lane_shift(reds, side, s)
        shut = side == blocked or shift > room[side] or beside(reds, side, shift, s)
        return shift + (s.cross_cost_m if crosses else 0.0) + (math.inf if shut else 0.0)
    if keep and not math.isinf(cost(keep)):
        return keep
    away = -1.0 if red[1] > 0 else 1.0
    side = -away if cost(-away) < cost(away) else away
    return 0.0 if math.isinf(cost(side)) else side


def lane_dodge(reds: tuple[Point, ...], s: AvoidSettings, a: ArenaSettings,
               pose: tuple[float, float, float] | None, blocked: float | None,
               keep: float | None) -> tuple[float, tuple[float, float]]:
    """The side of :func:`choose_side` (walls from the pose) and the profile for the red
    ball in the lane: near (mostly sideways) or far."""
    red = nearest_in(reds, s, s.band_m) or (0.0, 0.0)
    room = {side: math.inf if pose is None else walls.room(pose, 0.0, side, a)
            for side in (1.0, -1.0)}
    near = red[0] < s.near_m
    return choose_side(reds, red, s, room, blocked, keep), (
        (s.near_forward, s.near_lateral) if near else (s.far_forward, s.far_lateral))


def detour(reds: tuple[Point, ...], target: Point, reach_m: float, s: AvoidSettings,
           a: ArenaSettings, pose: tuple[float, float, float]) -> Point | None:
    """Where to dodge to, robot frame: the farthest point, in a straight line from here, of
    the shortest way to within ``reach_m`` of ``target`` on which the body (at this heading)
    keeps each red ball's centre ``detour_ahead_m`` ahead or behind or ``detour_lateral_m``
    aside, and the walls the margin by the pose; None when there is no such way. A side
    choice by lanes alone boxed itself in among three red balls: backing out, driving
    back in, for a minute."""
    g, ext = s.detour_grid_m, s.detour_extent_m
    i0, i1 = math.floor((min(0.0, target[0]) - ext) / g), math.ceil((max(0.0, target[0]) + ext) / g)
    j0, j1 = math.floor((min(0.0, target[1]) - ext) / g), math.ceil((max(0.0, target[1]) + ext) / g)
    us, vs = np.meshgrid(np.arange(i0, i1 + 1) * g, np.arange(j0, j1 + 1) * g, indexing="ij")
    gaps = walls.wall_gaps(pose, a, us, vs)
    free = gaps >= min(a.wall_margin_m, float(gaps[-i0, -j0]) - 1e-3)
    for px, py in reds:
        ax, ay = s.detour_ahead_m, s.detour_lateral_m
        if abs(px) < ax and abs(py) < ay:  # already nearer: the way only goes no nearer
            if abs(px) / ax > abs(py) / ay:
                ax = abs(px) - 1e-3
            else:
                ay = abs(py) - 1e-3
        free &= ~((np.abs(us - px) < ax) & (np.abs(vs - py) < ay))
    start = (-i0, -j0)
    free[start] = True
    path = grid_path(free, start, (target[0] / g - i0, target[1] / g - j0), reach_m / g)
    if path is None or len(path) < 2:
        return None
    corner = next((c for c in reversed(path[1:]) if line_free(free, start, c)), path[1])
    return ((corner[0] + i0) * g, (corner[1] + j0) * g)


class RedInPath(MissionBehaviour):
    """SUCCESS when a red ball blocks the path while the robot drives; FAILURE otherwise,
    and always during the forced push or a turn on the spot (which sweeps red balls through
    the band without driving at them). A red ball more than ``past_target_m`` beyond the
    blue ball being tracked is not in the path: the push stops short of it (dodging it
    only turned the robot away from its ball and back, again and again). On the way home
    (``goal``) a red ball beyond the green balls in view is not in the path either: the
    basket wall stands just behind them, so it is a blob over the wall (one such started a
    dodge in the final approach, which then released the balls 0.3 m beside the basket)."""

    reads = (PUSHING, RED_MEMORY, SENT)

    def __init__(self, s: AvoidSettings, name: str, corridor_m: float | None = None,
                 goal: bool = False) -> None:
        super().__init__(name)
        self.s, self.corridor_m, self.goal = s, corridor_m, goal

    def reach(self) -> float:
        """How far ahead a red ball can be in the path, m."""
        s, obs = self.s, self.obs
        if obs is None:
            return s.trigger_m
        if self.goal:
            return min([s.trigger_m, *(b.x for b in obs.green)])
        target = None if self.corridor_m is None else pick_target(obs.blue, self.corridor_m)
        return s.trigger_m if target is None else min(s.trigger_m, target.x + s.past_target_m)

    def update(self) -> Status:
        s, sent = self.s, self.bb.get(SENT)
        if self.bb.get(PUSHING) or (sent.forward <= 0.0 and sent.left == 0.0):
            return Status.FAILURE
        red = nearest_in(self.bb.get(RED_MEMORY), s, s.band_m, self.reach())
        return Status.FAILURE if red is None else Status.SUCCESS


class Dodge(MissionBehaviour):
    """RUNNING while driving diagonally toward the nearer free lane (see
    :func:`choose_side`); SUCCESS once the lane is free (:func:`lane_free`), or after
    ``max_dodge_s``. The side and the profile are chosen once, when the dodge begins; while
    a red ball nearer than ``near_m`` is ahead on that side or in the lane the move is
    sideways only. With both sides shut it moves, at its heading, to the :func:`detour`
    corner, planned again from each corner reached, up to ``detour_corners`` (SUCCESS when
    the lane is free or no way is left); else it backs out for ``max_reverse_s``. On the
    way to a blue ball the first time boxed in backs out (detours there drove at the ball
    with the red one still in the lane), the next one takes the detour. A dodge that ran
    out of time without clearing the ball (a wall or the wall filter in the way) makes the
    next one go the other way."""

    reads = (RED_MEMORY, POSE)

    def __init__(self, s: AvoidSettings, drive: DriveCalibration, arena: ArenaSettings,
                 corridor_m: float, goal_reach_m: float | None, name: str) -> None:
        super().__init__(name)
        self.s, self.cal, self.arena = s, drive, arena
        self.corridor_m, self.goal_reach_m = corridor_m, goal_reach_m
        self.side, self.profile, self.since, self.limit = 1.0, (0.0, 0.0), 0.0, 0.0
        self.corner: Point | None = None  # the detour's corner, world frame
        self.move: Point = (0.0, 0.0)  # ... and as it was seen from where the move began
        self.blocked: float | None = None  # the side of the last dodge that did not clear
        self.cleared: tuple[float, float] | None = None  # the last dodge that did: side, when
        self.backed_out = False  # the last dodge backed out
        self.turns = 0  # corners of the detour passed

    def plan(self, reds: tuple[Point, ...], pose: tuple[float, float, float] | None) -> bool:
        """Aims the move at the detour's corner; False when there is none."""
        s, goal = self.s, self.goal_reach_m is not None
        target = target_point(self.obs, goal, self.corridor_m)
        reach = s.detour_reach_m if self.goal_reach_m is None else self.goal_reach_m
        corner = None if target is None or pose is None else \
            detour(reds, target, reach, s, self.arena, pose)
        if corner is None:
            return False
        self.profile = self.cal.toward(*corner, s.detour_speed)
        self.side = math.copysign(1.0, self.profile[1])
        self.corner, self.move = from_frame(corner, pose[:2], pose[2]), corner
        speed = math.hypot(*self.cal.motion(*self.profile, 0.0, 1.0)[:2])
        self.limit = self.now - self.since + max(s.max_dodge_s, 2.0 * math.hypot(*corner) / speed)
        return True

    def initialise(self) -> None:
        s, reds, pose = self.s, self.bb.get(RED_MEMORY), self.bb.get(POSE)
        self.since, self.corner, self.turns = self.now, None, 0
        keep = None if self.cleared is None or self.now - self.cleared[1] > s.keep_side_s \
            else self.cleared[0]
        self.side, self.profile = lane_dodge(reds, s, self.arena, pose, self.blocked, keep)
        self.blocked = None
        self.limit = s.max_dodge_s if self.side else s.max_reverse_s
        if not self.side and (self.goal_reach_m is not None or self.backed_out):
            self.plan(reds, pose)
        self.backed_out = not self.side

    def update(self) -> Status:
        s, reds, pose = self.s, self.bb.get(RED_MEMORY), self.bb.get(POSE)
        ahead = None if self.corner is None or pose is None else \
            to_frame(self.corner, pose[:2], pose[2])
        if ahead is not None and ahead[0] * self.move[0] + ahead[1] * self.move[1] <= 0.0:
            # at the corner: on to the next one of the way, from here
            self.turns += 1
            ahead = self.move if self.turns < s.detour_corners and self.plan(reds, pose) \
                else None  # the new corner, as plan() saw it from here
        if lane_free(reds, s) or (self.corner is not None and ahead is None):
            self.cleared = (self.side, self.now) if self.side else None
            return Status.SUCCESS
        if self.now - self.since >= self.limit:
            self.blocked = self.side or None
            return Status.SUCCESS
        if self.corner is not None:
            self.drive(forward=self.profile[0], left=self.profile[1])
            self.feedback_message = f"detour to ({ahead[0]:+.2f}, {ahead[1]:+.2f})"
            return Status.RUNNING
        if self.side == 0.0:  # both ways shut: back straight out, then choose again
            self.drive(forward=-s.reverse)
            self.feedback_message = "dodge: back out"
            return Status.RUNNING
        sweeping = any(0.0 < p[0] < s.near_m and self.side * p[1] > -s.band_m for p in reds)
        self.drive(forward=0.0 if sweeping else self.profile[0],
                   left=self.side * self.profile[1])
        self.feedback_message = "dodge " + ("left" if self.side > 0 else "right")
        return Status.RUNNING


class TurnBack(MissionBehaviour):
    """RUNNING while turning on the spot back to the target; SUCCESS when facing it, when it
    is not in view, when a red ball is within reach of the turning corners
    (``sweep_clear_m``), or after ``max_turn_back_s``. What it turned, also when halted, goes
    into ``/mission/heading_correction``."""

    reads = (HEADING_CORRECTION, RED_MEMORY)
    writes = (HEADING_CORRECTION,)

    def __init__(self, s: AvoidSettings, drive: DriveCalibration, corridor_m: float,
                 goal: bool, name: str) -> None:
        super().__init__(name)
        self.s, self.cal, self.corridor_m, self.goal = s, drive, corridor_m, goal
        self.since = self.last = self.turned = self.turn_dir = 0.0

    def initialise(self) -> None:
        self.since = self.last = self.now
        self.turned = self.turn_dir = 0.0

    def terminate(self, new_status: Status) -> None:
        self.bb.set(HEADING_CORRECTION, self.bb.get(HEADING_CORRECTION) - self.turned)
        self.turned = self.turn_dir = 0.0  # recorded once, however often it is stopped

    def update(self) -> Status:
        s, now = self.s, self.now
        self.turned += self.turn_dir * self.cal.turn_rate(s.turn_speed) * (now - self.last)
        self.last = now
        bearing = target_bearing(self.obs, self.goal, self.corridor_m)
        swept = any(math.hypot(*p) < s.sweep_clear_m for p in self.bb.get(RED_MEMORY))
        if bearing is None or abs(bearing) <= math.radians(s.turn_back_deg) or swept or \
                now - self.since > s.max_turn_back_s:
            return Status.SUCCESS
        self.turn_dir = math.copysign(1.0, bearing)
        self.drive(turn=self.turn_dir * s.turn_speed)
        self.feedback_message = f"turn back {math.degrees(bearing):+.0f}°"
        return Status.RUNNING


def avoid_red(s: AvoidSettings, drive: DriveCalibration, arena: ArenaSettings,
              corridor_m: float, tag: str, goal_reach_m: float | None = None
              ) -> py_trees.behaviour.Behaviour:
    """FAILURE when no red ball blocks the path, or once dodged and turned back (the next
    branch acts); RUNNING while dodging and turning back. ``goal_reach_m``: on the way
    home, how near the middle of the green balls the detour may end."""
    goal = goal_reach_m is not None
    steps = Sequence(f"Dodge red {tag}", memory=True, children=[
        RedInPath(s, f"Red in path {tag}?", None if goal else corridor_m, goal),
        Dodge(s, drive, arena, corridor_m, goal_reach_m, f"Dodge {tag}"),
        TurnBack(s, drive, corridor_m, goal, f"Turn back {tag}")])
    return SuccessIsFailure(f"AvoidRed {tag}", steps)


class SlowNearRed:
    """A command filter, after the tree: near a red ball ahead of the path the forward
    speed is capped, so a dodge that begins there has room to clear it whatever the drive's
    true speed (a fast approach left a slow-calibrated robot no room)."""

    name = "Slow near red balls"
    reads = (RED_MEMORY,)

    def __init__(self, s: AvoidSettings) -> None:
        self.s = s

    def __call__(self, cmd: MotionCommand, values: dict[str, object]) -> MotionCommand:
        s = self.s
        reds: tuple[Point, ...] = values[RED_MEMORY] or ()  # type: ignore[assignment]
        if cmd.forward <= s.slow_forward or \
                nearest_in(reds, s, s.slow_band_m, s.slow_within_m) is None:
            return cmd
        return dataclasses.replace(cmd, forward=s.slow_forward)


class KeepOffRed:
    """A command filter, after the tree and before the wall filter: the motion that brings
    the body nearer a red ball (seen or remembered) already within ``keep_off_m`` of its
    outline is taken out (turns are left alone: the turning behaviours keep their own
    clearance, and a turn held back would leave a search turning for ever). Whatever a behaviour
    wants (a sideways correction toward a ball beside a red one, a dodge, backing off),
    the body does not go on into a red ball; the rest of the motion stays."""

    name = "Keep off red balls"
    reads = (RED_MEMORY,)

    def __init__(self, s: AvoidSettings, a: ArenaSettings) -> None:
        self.s, self.hl, self.hw = s, a.body_length_m / 2, a.body_width_m / 2

    def __call__(self, cmd: MotionCommand, values: dict[str, object]) -> MotionCommand:
        reds: tuple[Point, ...] = values[RED_MEMORY] or ()  # type: ignore[assignment]
        f, left = cmd.forward, cmd.left
        for px, py in reds:
            qx, qy = nearest_on_box((px, py), self.hl, self.hw)  # nearest point of the body
            gap = math.hypot(px - qx, py - qy)
            if gap >= self.s.keep_off_m or gap == 0.0:
                continue
            nx, ny = (px - qx) / gap, (py - qy) / gap  # from the body toward the ball
            toward = f * nx + left * ny
            if toward > 0.0:
                f, left = f - toward * nx, left - toward * ny
        if (f, left) == (cmd.forward, cmd.left):
            return cmd
        return dataclasses.replace(cmd, forward=f, left=left)
