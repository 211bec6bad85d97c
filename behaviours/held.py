"""Knowing which balls it holds: WatchPickups, AllHeld, and the vantage-point search.

A push that ends counts its ball held (TrackBlue adds where the mouth took it in to
``/mission/held``, and whether the camera saw it go in). WatchPickups checks one it did
not see: a blue ball seen on the floor near that place soon after was not taken in, so it
leaves ``/mission/held`` for ``/mission/missing``,
where it is kept where it is seen (a ball that rolled) and dropped once the camera looks
at its place and does not see it. Home waits for AllHeld; before that the rest is
fetched: a route to a missing ball, else SearchFromVantage, which looks from places that
cover the arena instead of spinning in one, and gives up after ``give_up_s``.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from corral.behaviours.algorithms.balls import on_floor
from corral.behaviours.algorithms.pickups import Held
from corral.behaviours.algorithms.routes import path_blocked
from corral.behaviours.base import Condition, MissionBehaviour
from corral.behaviours.blackboard import (
    BALLS,
    COLLECTED,
    HELD,
    HOMEWARD,
    LANDMARKS,
    MISSING,
    PLAN,
    POSE,
    PUSHING,
    RED_MEMORY,
    SKIPPED,
    TAKEN,
)
from corral.behaviours.memory import in_view
from corral.behaviours.plan import planned_left, stage_done
from corral.behaviours.route import blues_kept_off, remembered_reds, route_to_look, steer
from corral.behaviours.settings import (
    ArenaSettings,
    DriveCalibration,
    FetchSettings,
    MarginSettings,
    MemorySettings,
    RouteSettings,
)
from corral.perception.geometry import Point, Pose2, distance


class WatchPickups(MissionBehaviour):
    """Always SUCCESS; on each new frame, checks recent unsure pick-ups and the balls missing.

    A pick-up seen (``sure``) is not undone by a ball seen near it: measured on tuning
    arenas 0-199 (varied), all 9 such refutations were wrong (another ball, or a pose
    error), and each cost a vantage search.
    """

    commands = False  # gathers data: never moves the robot
    reads = (HELD, MISSING, POSE, PLAN, TAKEN, BALLS, COLLECTED, SKIPPED, HOMEWARD)
    writes = (HELD, MISSING)

    def __init__(self, fetch: FetchSettings, memory: MemorySettings, start: Pose2,
                 expected: int = 3, name: str = "Watch pick-ups") -> None:
        """``expected``: the blue balls the arena holds (held and on the floor together)."""
        super().__init__(name)
        self.fetch, self.memory, self.start, self.expected = fetch, memory, start, expected
        self.unseen: dict[Point, int] = {}  # frames a missing ball's place was looked at
        self.last_frame: int | None = None
        self.last_at = -math.inf  # the newest pick-up already checked against the missing
        self.modelled: tuple[Point, ...] = ()  # the model's balls added to the missing last

    def believable(self, held: list[Held], on_floor: int) -> list[Held]:
        """The pick-ups that the balls the model has on the floor leave possible.

        The arena holds ``expected`` blue balls: with ``on_floor`` of them seen on the floor
        (in enough frames), no more can be held; the pick-ups least sure, then the latest,
        were not (a push counted on a ball that was not there, or one that slipped away).
        """
        room = max(0, self.expected - on_floor)
        if len(held) <= room:
            return held
        ranked = sorted(held, key=lambda h: (h.sure, -h.at), reverse=True)
        keep = ranked[:room]
        return [h for h in held if h in keep]

    def update(self) -> Status:
        """Refutes pick-ups seen on the floor; keeps the missing balls where they are seen."""
        pose, obs, fetch, now = self.bb.get(POSE), self.obs, self.fetch, self.now
        if pose is None or obs is None or obs.frame == self.last_frame:
            return Status.SUCCESS
        self.last_frame = obs.frame
        held = list(self.bb.get(HELD))
        missing = [m for m in self.bb.get(MISSING) if m not in self.modelled]
        seen = [pose.apply(b.xy) for b in obs.blue]
        others = planned_left(self.bb.get(PLAN), self.start, self.bb.get(TAKEN))  # not missed
        floor = [q for q in seen if all(distance(q, o) > fetch.plan_match_m for o in others)]
        for h in [h for h in held if not h.sure and now - h.at <= fetch.recheck_s]:
            q = min(floor, key=lambda q: distance(h.place, q), default=None)
            if q is not None and distance(h.place, q) <= fetch.lost_m:
                held.remove(h)
                missing.append(q)
        fresh = [h.place for h in held if h.at > self.last_at]  # pushed in since the last frame
        self.last_at = max([self.last_at, *(h.at for h in held)])
        missing = [m for m in missing if all(distance(m, p) > fetch.lost_m for p in fresh)]
        kept = []
        for m in missing:  # moved to where it is seen, or dropped once looked for in vain
            q = min(seen, key=lambda q: distance(m, q), default=None)
            if q is not None and distance(m, q) <= fetch.match_m:
                self.unseen[q] = 0
                kept.append(q)
                continue
            self.unseen[m] = self.unseen.get(m, 0) + in_view(self.memory, pose.relative(m))
            if self.unseen[m] < fetch.unseen_frames:
                kept.append(m)
        floor = [b.stop() for b in on_floor(self.bb.get(BALLS), "blue")
                 if b.frames >= self.memory.trust_frames]
        plan = self.bb.get(PLAN)
        done = plan is not None and stage_done(plan, plan.stages - 1, self.bb.get(COLLECTED),
                                               self.bb.get(SKIPPED))
        if done:  # every stage is over: the planned balls still on the floor are missed too
            others = []
            if not self.bb.get(HOMEWARD):  # (once home is next, what is held is decided)
                held = self.believable(held, len(floor))
        self.modelled = tuple(  # the model's blue balls on the floor that no plan goes for
            p for p in floor if all(distance(p, o) > fetch.plan_match_m for o in others)
            and all(distance(p, k) > fetch.match_m for k in kept))
        self.bb.set(HELD, tuple(held))
        self.bb.set(MISSING, (*kept, *self.modelled))
        self.feedback_message = f"{len(held)} held, {len(kept)} missing"
        return Status.SUCCESS


class CheckPickup(MissionBehaviour):
    """RUNNING while backing off to look where an unsure pick-up was made; else SUCCESS.

    A pick-up the camera did not see go in (``Held.sure`` false) is looked at: the robot
    backs straight off until the place is ``look_from_m`` ahead (where the camera sees a
    ball on the floor), and watches ``look_frames`` frames. WatchPickups takes a ball seen
    there out of ``/mission/held``; none seen, the pick-up is sure. After ``check_s`` it
    counts as sure either way.
    """

    stage = "search"

    reads = (HELD, POSE)
    writes = (HELD,)

    def __init__(self, fetch: FetchSettings, memory: MemorySettings, name: str) -> None:
        super().__init__(name)
        self.fetch, self.memory = fetch, memory
        self.checking: Held | None = None
        self.began, self.frames, self.last_frame = 0.0, 0, -1

    def confirm(self, h: Held) -> None:
        """Marks ``h`` sure."""
        self.bb.set(HELD, tuple(Held(x.place, True, x.at) if x == h else x
                                for x in self.bb.get(HELD)))

    def update(self) -> Status:
        """Backs off to look at the newest unsure pick-up; SUCCESS once it is settled."""
        pose, fetch, now = self.bb.get(POSE), self.fetch, self.now
        unsure = [h for h in self.bb.get(HELD) if not h.sure]
        if not unsure or pose is None:
            self.feedback_message = "every pick-up seen"
            return Status.SUCCESS
        h = unsure[-1]
        if h != self.checking:
            self.checking, self.began, self.frames = h, now, 0
        rel = pose.relative(h.place)
        looking = rel[0] >= fetch.look_from_m and \
            abs(math.atan2(rel[1], rel[0])) <= math.radians(self.memory.half_fov_deg)
        if looking and self.obs is not None and self.obs.frame != self.last_frame:
            self.frames += 1
        self.last_frame = -1 if self.obs is None else self.obs.frame
        if self.frames >= fetch.look_frames or now - self.began > fetch.check_s:
            self.confirm(h)
            self.feedback_message = "not on the floor: held"
            return Status.SUCCESS
        self.drive(forward=0.0 if looking else -fetch.check_speed)
        self.feedback_message = "looking at the pick-up" if looking else \
            "backing off to look at the pick-up"
        return Status.RUNNING


class BlueInView(Condition):
    """SUCCESS when a blue ball is in view, or one is being pushed in.

    Fetching, the reflexes act only then (a push goes on blind, the ball too near to be seen).
    """

    reads = (PUSHING,)

    def __init__(self, name: str = "Blue ball in view?") -> None:
        super().__init__(name)

    def update(self) -> Status:
        """SUCCESS when this tick's Observation shows a blue ball, or a push is under way."""
        seen = self.obs is not None and bool(self.obs.blue)
        return Status.SUCCESS if seen or self.bb.get(PUSHING) else Status.FAILURE


class Homeward(MissionBehaviour):
    """SUCCESS at once; writes ``/mission/homeward``: the fetch is over, home is next."""

    commands = False  # records a decision: never moves the robot
    writes = (HOMEWARD,)

    def __init__(self, name: str = "Homeward") -> None:
        super().__init__(name)

    def update(self) -> Status:
        """Marks the decision made."""
        self.bb.set(HOMEWARD, True)
        return Status.SUCCESS


class AllHeld(Condition):
    """SUCCESS when every expected ball is held, or the robot already heads home."""

    reads = (HELD, HOMEWARD)

    def __init__(self, expected: int, name: str = "Every ball held?") -> None:
        super().__init__(name)
        self.expected = expected

    def update(self) -> Status:
        """SUCCESS when ``/mission/held`` has every ball."""
        held = len(self.bb.get(HELD))
        self.feedback_message = f"{held} of {self.expected} held"
        return Status.SUCCESS if held >= self.expected or self.bb.get(HOMEWARD) else \
            Status.FAILURE


class SearchFromVantage(MissionBehaviour):
    """RUNNING while driving to a vantage point or turning there; FAILURE once given up.

    The vantage points are taken nearest first; at each the robot turns ``look_deg``. The
    branches before it (tracking a blue ball seen) take over as soon as one shows. After
    the last point, or ``give_up_s`` from its first tick, FAILURE: it goes home without.
    """

    stage = "search"

    reads = (POSE, RED_MEMORY, LANDMARKS, BALLS)

    def __init__(self, fetch: FetchSettings, route: RouteSettings, drive: DriveCalibration,
                 arena: ArenaSettings, margins: MarginSettings | None = None) -> None:
        """``margins``: the blue balls' gaps on the way grow with the model's σ."""
        super().__init__("SearchFromVantage")
        self.fetch, self.route, self.cal, self.arena = fetch, route, drive, arena
        self.margins = margins
        self.began: float | None = None
        self.left: list[Point] = []
        self.points: tuple[Point, ...] = ()
        self.turned, self.last = 0.0, 0.0

    def reds(self, pose: Pose2) -> list[Point]:
        """The red balls remembered, world frame."""
        return remembered_reds(pose, self.bb.get(RED_MEMORY), self.bb.get(LANDMARKS),
                               self.fetch.match_m)

    def plan(self, pose: Pose2) -> bool:
        """Plans the way to the first vantage point not yet looked from; False if there is none.

        A vantage point within the route's clearance of a red ball is no place to turn (the
        body's corners sweep it), and one no route reaches is not driven to straight.
        """
        route = route_to_look(pose, self.left[0], self.reds(pose), self.arena, self.route,
                              blues_kept_off(self.bb.get(BALLS), self.route, self.margins))
        self.points = () if route is None else route
        return route is not None

    def next_point(self, pose: Pose2) -> None:
        """Takes the nearest vantage point not yet looked from that a route reaches."""
        self.left.sort(key=lambda p: distance(p, pose.xy))
        while self.left and not self.plan(pose):
            self.left.pop(0)
        self.turned = 0.0

    def update(self) -> Status:
        """Drives to the next vantage point, then turns there; FAILURE once given up."""
        pose, now, cfg = self.bb.get(POSE), self.now, self.route
        if self.began is None:
            self.began, self.left, self.last = now, list(self.fetch.vantage), now
            if pose is not None:
                self.next_point(pose)
        dt, self.last = now - self.last, now
        if not self.left or now - self.began > self.fetch.give_up_s:
            self.drive()
            self.feedback_message = f"given up after {now - self.began:.0f} s"
            return Status.FAILURE
        if pose is None:
            self.drive()
            return Status.RUNNING
        while self.points and distance(pose.xy, self.points[0]) <= cfg.waypoint_m:
            self.points = self.points[1:]
        if self.points and path_blocked((pose.xy, *self.points), self.reds(pose), cfg.blocked_m) \
                and not self.plan(pose):  # a red ball seen on the way: round it, or the next
            self.left.pop(0)
            if self.left:
                self.next_point(pose)
            self.drive()
            return Status.RUNNING
        if self.points:
            forward, left, turn = steer(self.cal, cfg, pose, self.points[0], self.points[0])
            self.drive(forward=forward, left=left, turn=turn)
            self.feedback_message = f"to vantage ({self.left[0][0]:.1f}, {self.left[0][1]:+.1f})"
            return Status.RUNNING
        self.turned += self.cal.turn_rate(self.fetch.turn_speed) * min(dt, 0.5)
        near = any(math.hypot(*r) < cfg.red_clear_m for r in self.bb.get(RED_MEMORY))
        if self.turned >= math.radians(self.fetch.look_deg) or near:  # a red ball beside: on
            self.left.pop(0)
            if self.left:
                self.next_point(pose)
            self.drive()
            self.feedback_message = "looked: on to the next"
            return Status.RUNNING
        self.drive(turn=self.fetch.turn_speed)
        self.feedback_message = f"looking from ({self.left[0][0]:.1f}, " \
            f"{self.left[0][1]:+.1f}): {math.degrees(self.turned):.0f}°"
        return Status.RUNNING
