"""FollowRoute and ProgressGuard: each leg driven as a route around the red balls remembered.

A leg goes to a planned ball, home to the basket, or to a ball that must be fetched. Its
target is where the pose puts it (a ball seen near there refines it: one that rolled is
re-planned at its new place). When the straight way passes every red ball by ``pass_m``
the reflexes (TrackBlue, AlignToGoal, AvoidRed) drive it as tuned; else FollowRoute plans
a route on the clearance grid (behaviours.algorithms.routes), commits to it, and plans
again only when a red ball blocks it, the pose jumps, or the target moves. ProgressGuard
watches every leg: one that gets no nearer its goal for ``guard_window_s`` (a dodge that
livelocks between two red balls) is routed anew around the place it stalled at.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from corral.behaviours.algorithms.balls import BallEstimate, on_floor
from corral.behaviours.algorithms.routes import (
    Route,
    clearance_grid,
    path_blocked,
    plan_route,
    short_of,
    straight_clear,
)
from corral.behaviours.base import MissionBehaviour, clamp
from corral.behaviours.blackboard import (
    BALLS,
    LANDMARKS,
    MISSING,
    PLAN,
    POSE,
    POSE_COV,
    PUSHING,
    RED_MEMORY,
    ROUTE,
    TAKEN,
)
from corral.behaviours.drive import DriveCalibration
from corral.behaviours.plan import planned_left, planned_target
from corral.behaviours.settings import (
    AlignSettings,
    ArenaSettings,
    FetchSettings,
    MarginSettings,
    RouteSettings,
)
from corral.perception.geometry import Point, Pose2, distance, sigma_max

HOME, FETCH = "home", "fetch"
PAUSED_S = 1.0  # the guard not ticked this long (a halt, another branch): its watch restarts


def remembered_reds(pose: Pose2, near: tuple[Point, ...],
                    landmarks: tuple[tuple[str, float, float], ...], match_m: float
                    ) -> list[Point]:
    """The red balls remembered near (robot frame) and the survey's, in the world frame."""
    here = [pose.apply(p) for p in near]
    surveyed = [(x, y) for colour, x, y in landmarks if colour == "red"]
    return here + [p for p in surveyed if all(distance(p, q) > match_m for q in here)]


def blues_kept_off(balls: tuple[BallEstimate, ...], route: RouteSettings,
                   margins: MarginSettings | None, spare: Point | None = None,
                   spare_m: float = 0.0) -> list[tuple[Point, float]]:
    """The model's blue balls on the floor that a route keeps off, each with its clearance.

    Every one but the ball being gone for (within ``spare_m`` of ``spare``): brushed, a ball
    rolls off where the plan has it. The clearance grows by k σ of the model's place.
    """
    out = []
    for b in on_floor(balls, "blue"):
        if spare is not None and distance(b.xy, spare) <= spare_m:
            continue
        extra = 0.0 if margins is None else margins.sigmas * min(sigma_max(b.cov), margins.cap_m)
        out.append((b.xy, route.blue_clear_m + extra))
    return out


def route_to_look(pose: Pose2, point: Point, reds: list[Point], arena: ArenaSettings,
                  route: RouteSettings, blues: list[tuple[Point, float]] | None = None
                  ) -> tuple[Point, ...] | None:
    """The waypoints to a point to look from (not where the body stands), or None.

    None when a red ball is within the route's clearance of the point (turning there, the
    body's corners sweep it) or no route reaches it: a point to look from is never driven
    to straight. ``blues``: the blue balls kept off on the way (:func:`blues_kept_off`).
    """
    if any(distance(r, point) < route.red_clear_m for r in reds):
        return None
    way = plan_route(pose.xy, point, route.waypoint_m,
                     clearance_grid(reds, arena, route, balls=blues or ()))
    return None if way is None else tuple(way[1:])


def steer(cal: DriveCalibration, route: RouteSettings, pose: Pose2, waypoint: Point,
          face: Point) -> tuple[float, float, float]:
    """The (forward, left, turn) command toward ``waypoint`` while turning to ``face``.

    Holonomic: the translation goes straight at the waypoint whatever the heading, at
    ``speed``, unless the waypoint is also what it faces: then it slows with the cosine of
    the waypoint's bearing, turning first, so the camera looks where it goes.
    """
    ahead, facing = pose.relative(waypoint), pose.relative(face)
    forward, left = cal.toward(*ahead, route.speed)
    if face == waypoint:
        k = max(0.0, math.cos(math.atan2(ahead[1], ahead[0])))
        forward, left = k * forward, k * left
    turn = clamp(route.turn_gain * math.atan2(facing[1], facing[0]), route.max_turn)
    return forward, left, turn


class Leg(MissionBehaviour):
    """What the route's behaviours share: the leg's target and the red balls, world frame."""

    reads: tuple[str, ...] = (POSE, RED_MEMORY, LANDMARKS, PLAN, TAKEN, MISSING, ROUTE, BALLS)
    writes: tuple[str, ...] = (ROUTE,)

    def __init__(self, name: str, leg: int | str, route: RouteSettings, arena: ArenaSettings,
                 align: AlignSettings, fetch: FetchSettings) -> None:
        super().__init__(name)
        self.leg, self.route, self.arena, self.fetch = leg, route, arena, fetch
        self.tag = leg if isinstance(leg, str) else str(leg + 1)
        self.reach = {HOME: align.handoff_m, FETCH: route.fetch_approach_m}.get(
            self.tag, route.approach_m)

    @property
    def stage(self) -> str:  # type: ignore[override]  # by phase: the base has a constant
        """The stage whose time a tick of this leg counts to."""
        return {HOME: "home", FETCH: "search"}.get(self.tag, "approach")

    def target(self, pose: Pose2) -> Point | None:
        """Where the leg goes, world frame: the ball (refined by a sighting), or the basket."""
        if self.leg == HOME:
            return self.arena.basket
        if self.leg == FETCH:
            known = self.bb.get(MISSING)
            known_at = min(known, key=lambda p: distance(p, pose.xy), default=None)
        else:
            known_at = planned_target(self.bb.get(PLAN), int(self.leg), self.arena.start,
                                      self.bb.get(TAKEN), self.bb.get(BALLS))
        seen = [pose.apply(b.xy) for b in (self.obs.blue if self.obs is not None else ())]
        if known_at is None:
            return None
        near = [p for p in seen if distance(p, known_at) <= self.fetch.match_m]
        return min(near, key=lambda p: distance(p, known_at), default=known_at)

    def reds(self, pose: Pose2) -> list[Point]:
        """The red balls remembered near, and the survey's, world frame."""
        return remembered_reds(pose, self.bb.get(RED_MEMORY), self.bb.get(LANDMARKS),
                               self.fetch.match_m)

    def other_blues(self, target: Point, margins: MarginSettings | None
                    ) -> list[tuple[Point, float]]:
        """The blue balls on the floor but the target, each with its clearance, kept off.

        The model's; without one, the planned balls not taken in. Brushed, a ball rolls
        away from where the plan and the landmarks have it.
        """
        balls = self.bb.get(BALLS)
        if balls:
            return blues_kept_off(balls, self.route, margins, target, self.fetch.match_m)
        world = planned_left(self.bb.get(PLAN), self.arena.start, self.bb.get(TAKEN))
        return [(p, self.route.blue_clear_m) for p in world
                if distance(p, target) > self.fetch.match_m]

    def current(self) -> Route:
        """This leg's route so far (a route of another leg is not this one's)."""
        route = self.bb.get(ROUTE)
        return route if route.leg == self.tag else Route(self.tag)


class FollowRoute(Leg):
    """RUNNING while driving a route's waypoints; FAILURE when the leg needs no route.

    FAILURE (the reflexes act) during a push, and from the moment it hands the leg over:
    the target is within reach (faced first), the straight way is clear (by
    ``hysteresis_m`` more once following; not after a stall, nor when fetching: then the
    route is driven to its end), or no route exists. While RUNNING it moves holonomically
    toward the next waypoint and turns to face the target, so the camera sees it; the
    route is kept until it is blocked.
    """

    reads = (*Leg.reads, PUSHING, POSE_COV)

    def __init__(self, leg: int | str, route: RouteSettings, drive: DriveCalibration,
                 arena: ArenaSettings, align: AlignSettings, fetch: FetchSettings,
                 margins: MarginSettings | None = None) -> None:
        """``margins``: the route's gaps widen with the pose's σ (None: the base gaps alone)."""
        super().__init__(f"FollowRoute {leg if isinstance(leg, str) else leg + 1}", leg,
                         route, arena, align, fetch)
        self.cal, self.margins = drive, margins
        self.last: Point | None = None

    def face(self, pose: Pose2, target: Point) -> bool:
        """Turns on the spot to a target the camera could see but does not face; True then."""
        rel = pose.relative(target)
        bearing = math.atan2(rel[1], rel[0])
        if math.hypot(*rel) < self.route.face_from_m or \
                abs(bearing) <= math.radians(self.route.face_deg):
            return False
        self.drive(turn=math.copysign(self.route.max_turn, bearing))
        self.feedback_message = f"facing the target: {math.degrees(bearing):+.0f}°"
        return True

    def why_plan(self, r: Route, here: Point, target: Point, reds: list[Point]) -> str | None:
        """Why the route must be planned (again) now, or None to keep it."""
        if not r.points:
            return "planned"
        if r.target is None or distance(r.target, target) > self.route.target_moved_m:
            return "target moved"
        if self.last is not None and distance(self.last, here) > self.route.jump_m:
            return "pose jumped"
        if path_blocked((here, *r.points), reds, self.route.blocked_m):
            return "blocked"
        return None

    def hand_over(self, r: Route, target: Point, why: str, pose: Pose2) -> Status:
        """Leaves the leg to the reflexes (after facing a target in reach), for good.

        A leg handed over is not routed again unless the progress guard forces it or its
        target moves: the reflexes and the route do not take turns (each one's moves
        change what the other sees), and a red ball the map did not have is the dodges'.
        """
        facing = why == "there" and self.face(pose, target)  # handed once it faces it
        self.bb.set(ROUTE, Route(self.tag, (), target, r.replans, r.forced and facing,
                                 r.keep_out, r.stalls, handed=not facing))
        if not facing:
            self.feedback_message = why
        return Status.RUNNING if facing else Status.FAILURE

    def update(self) -> Status:
        """Plans when it must, then drives to the next waypoint facing the target."""
        pose, cfg = self.bb.get(POSE), self.route
        target = None if pose is None else self.target(pose)
        if pose is None or target is None or self.bb.get(PUSHING):
            self.feedback_message = "pushing" if target is not None else "no target"
            return Status.FAILURE
        here, r, reds = pose.xy, self.current(), self.reds(pose)
        moved = r.target is None or distance(r.target, target) > cfg.target_moved_m
        if r.handed and not r.forced and not moved:
            self.feedback_message = "the reflexes drive this leg"
            return Status.FAILURE
        extra = 0.0 if self.margins is None else self.margins.extra(self.bb.get(POSE_COV))
        margin = cfg.pass_m + extra + (cfg.hysteresis_m if r.points else 0.0)  # no flapping
        if distance(here, target) <= self.reach + cfg.waypoint_m:
            return self.hand_over(r, target, "there", pose)
        if not (r.forced or self.tag == FETCH) and straight_clear(
                here, short_of(here, target, self.reach), reds, margin):
            return self.hand_over(r, target, "straight way clear", pose)
        why, self.last = self.why_plan(r, here, target, reds), here
        if why is not None:
            points = plan_route(here, target, self.reach,
                                clearance_grid(reds, self.arena, cfg, r.keep_out, extra,
                                               self.other_blues(target, self.margins)))
            if points is None:
                return self.hand_over(r, target, "no route", pose)
            r = Route(self.tag, points, target, r.replans + 1, r.forced, r.keep_out, r.stalls)
        points = r.points
        while points and distance(here, points[0]) <= cfg.waypoint_m:
            points = points[1:]
        r = Route(r.leg, points, r.target, r.replans, r.forced, r.keep_out, r.stalls)
        self.bb.set(ROUTE, r)
        if not points:
            return self.hand_over(r, target, "there", pose)
        forward, left, turn = steer(self.cal, cfg, pose, points[0], target)
        self.drive(forward=forward, left=left, turn=turn)
        self.feedback_message = f"{why or 'route'}: to ({points[0][0]:.2f}, " \
            f"{points[0][1]:+.2f}), {len(points)} left, plan {r.replans}"
        return Status.RUNNING


class ProgressGuard(Leg):
    """FAILURE while the leg gets nearer its goal; RUNNING for one tick when it stalls.

    A leg farther than ``guard_far_m`` from its goal that gets no ``guard_progress_m``
    nearer in ``guard_window_s`` (the reflexes stepping from one red ball's lane into the
    next one's) has stalled: the route is forced (followed to its end, whatever the
    straight way looks like) and keeps ``guard_keep_out_m`` off the place ahead where it
    stalled. That tick it stops, so the tick log and ``run.mcap`` show it ran.
    """

    def __init__(self, leg: int | str, route: RouteSettings, arena: ArenaSettings,
                 align: AlignSettings, fetch: FetchSettings) -> None:
        super().__init__(f"Progress guard {leg if isinstance(leg, str) else leg + 1}", leg,
                         route, arena, align, fetch)
        self.anchor: tuple[float, float] | None = None  # (when, how far from the goal)
        self.last = -math.inf

    def update(self) -> Status:
        """Watches the distance to the goal; forces a new route when it stalls."""
        pose, cfg, now = self.bb.get(POSE), self.route, self.now
        target = None if pose is None else self.target(pose)
        paused, self.last = now - self.last > PAUSED_S, now
        if pose is None or target is None:
            self.anchor = None
            return Status.FAILURE
        d = distance(pose.xy, target)
        if d <= max(cfg.guard_far_m, self.reach) or paused or self.anchor is None or \
                d < self.anchor[1] - cfg.guard_progress_m:
            self.anchor = (now, d)
            return Status.FAILURE
        if now - self.anchor[0] < cfg.guard_window_s:
            return Status.FAILURE
        self.anchor = (now, d)
        r = self.current()
        place = short_of(pose.xy, target, max(0.0, d - cfg.guard_ahead_m))
        self.bb.set(ROUTE, Route(self.tag, (), target, r.replans, True,
                                 (*r.keep_out, place)[-3:], r.stalls + 1))
        self.drive()
        self.feedback_message = f"no progress in {cfg.guard_window_s:.0f} s: a new route " \
            f"round ({place[0]:.2f}, {place[1]:+.2f}), stall {r.stalls + 1}"
        return Status.RUNNING
