"""The searches: for a target out of view, and from vantage points for the balls missing.

SearchBlue and SearchGoal turn toward the target's side until it shows up (BackOff, in
back_off.py, first steps away from a ball believed too near for the camera to see).
SearchBlue gives its ball up; SearchGoal never gives up: it moves to look from farther
off. SearchFromVantage, once the plan's stages are over, drives routes to places that
cover the arena and looks from each, instead of spinning in one, and gives up after
``give_up_s``.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from corral.behaviours.algorithms.balls import BallEstimate
from corral.behaviours.algorithms.order import Plan
from corral.behaviours.algorithms.routes import path_blocked
from corral.behaviours.base import MissionBehaviour
from corral.behaviours.blackboard import (
    BALLS,
    HEADING_CORRECTION,
    LANDMARKS,
    PLAN,
    POSE,
    RED_MEMORY,
    SKIPPED,
    TAKEN,
)
from corral.behaviours.drive import DriveCalibration
from corral.behaviours.plan import planned_target
from corral.behaviours.route import blues_kept_off, remembered_reds, route_to_look, steer
from corral.behaviours.settings import (
    ArenaSettings,
    FetchSettings,
    MarginSettings,
    RouteSettings,
    SearchSettings,
)
from corral.perception.geometry import IDENTITY, Point, Pose2, distance, to_frame


def believed(plan: Plan | None, stage: int, start: Pose2, pose: Pose2,
             taken: tuple[int, ...], balls: tuple[BallEstimate, ...] = ()) -> Point | None:
    """Where the pose puts stage ``stage``'s ball (see :func:`planned_target`), robot frame."""
    target = planned_target(plan, stage, start, taken, balls)
    return None if target is None else to_frame(target, pose[:2], pose[2])


class Search(MissionBehaviour):
    """Turns on the spot toward the target's side; the turn counts as heading correction.

    Turns on the spot; what it turns is recorded as heading correction. The branch
    before it (tracking) takes over as soon as the target is seen.
    """

    stage = "search"

    reads: tuple[str, ...] = (PLAN, HEADING_CORRECTION, POSE, TAKEN, BALLS)
    writes: tuple[str, ...] = (HEADING_CORRECTION,)

    def __init__(self, name: str, search: SearchSettings, drive: DriveCalibration,
                 index: int | None, start: Pose2 = IDENTITY) -> None:
        super().__init__(name)
        self.search, self.cal, self.index, self.start = search, drive, index, start
        self.turned, self.last, self.direction = 0.0, 0.0, 1.0

    def initialise(self) -> None:
        """Turning toward the side where the pose puts the surveyed ball, else the planned side.

        ``turned`` is kept over interruptions (a dodge, a glimpse of a ball that went away),
        so a search does give up in the end.
        """
        plan = self.bb.get(PLAN)
        i = len(plan.order) if self.index is None else self.index
        angle = plan.angles[i] if plan is not None and i < len(plan.angles) else 0.0
        if self.index is not None and self.bb.get(POSE) is not None:
            ball = believed(plan, i, self.start, self.bb.get(POSE), self.bb.get(TAKEN),
                            self.bb.get(BALLS))
            angle = angle if ball is None else math.atan2(ball[1], ball[0])
        self.direction = -1.0 if angle < 0 else 1.0
        self.last = self.now

    def speed(self) -> float:
        """The turn command, fraction of full scale."""
        return self.search.turn_speed

    def step(self) -> bool:
        """Turn one tick; False once the whole search has been turned."""
        speed = self.speed()
        dt = self.now - self.last
        self.last = self.now
        self.turned += self.cal.turn_rate(speed) * dt
        self.bb.set(HEADING_CORRECTION, self.bb.get(HEADING_CORRECTION)
                    - self.direction * self.cal.turn_rate(speed) * dt)
        if self.turned >= math.radians(self.search.give_up_deg):
            self.drive()
            return False
        self.drive(turn=self.direction * speed)
        self.feedback_message = f"searched {math.degrees(self.turned):.0f}°"
        return True


class SearchBlue(Search):
    """Searches for stage ``index``'s ball; SUCCESS, with the stage given up, if none shows.

    SUCCESS after a full search with nothing found: the stage is given up (``/mission/
    skipped``) and the mission goes on without that ball.
    """

    reads = (*Search.reads, SKIPPED)
    writes = (*Search.writes, SKIPPED)

    def __init__(self, index: int, search: SearchSettings, drive: DriveCalibration,
                 start: Pose2 = IDENTITY) -> None:
        super().__init__(f"SearchBlue {index + 1}", search, drive, index=index, start=start)

    def update(self) -> Status:
        """Turns until the ball shows, or gives the stage up after a full turn."""
        if self.step():
            return Status.RUNNING
        self.bb.set(SKIPPED, self.bb.get(SKIPPED) + 1)
        return Status.SUCCESS


class SearchGoal(Search):
    """Turns for the green balls, slowing down; after a full turn, moves to look from afar.

    Never FAILURE: a search that turned ``give_up_deg`` without a green ball (the pose is off,
    or the balls are hidden from here) drives a route, round the red balls it remembers, to
    the next vantage point in front of the basket where none is near, facing the basket,
    where the green balls should be in view, and searches again there. The mission goes
    on with what it holds; only a real fault ends it.
    """

    reads = (*Search.reads, RED_MEMORY, LANDMARKS)  # and the model's blue balls: BALLS

    def __init__(self, search: SearchSettings, drive: DriveCalibration, route: RouteSettings,
                 arena: ArenaSettings, match_m: float, basket: Point = (0.05, 0.0)) -> None:
        """The vantage points are in front of ``basket`` (world frame).

        ``match_m``: a red ball seen this near a surveyed one is that one (``fetch.match_m``).
        """
        super().__init__("SearchGoal", search, drive, None)
        self.route, self.arena, self.match_m = route, arena, match_m
        self.basket, self.moves = basket, 0
        self.vantage: Point | None = None  # where it is moving to look from, world frame
        self.points: tuple[Point, ...] = ()  # the route's waypoints still ahead

    def speed(self) -> float:
        """The turn command: slower once it has turned ``slow_after_deg``."""
        slow = self.turned >= math.radians(self.search.slow_after_deg)
        return self.search.slow_speed if slow else self.search.turn_speed

    def reds(self, pose: Pose2) -> list[Point]:
        """The red balls remembered, world frame."""
        return remembered_reds(pose, self.bb.get(RED_MEMORY), self.bb.get(LANDMARKS),
                               self.match_m)

    def choose(self, pose: Pose2) -> None:
        """The next vantage point whose route is clear of the red balls, and its route.

        None (search again from here) when no vantage point is clear of them.
        """
        ranges = self.search.vantage_m
        self.vantage = None
        for k in range(len(ranges)):
            point = (self.basket[0] + ranges[(self.moves + k) % len(ranges)], self.basket[1])
            route = route_to_look(pose, point, self.reds(pose), self.arena, self.route,
                                  blues_kept_off(self.bb.get(BALLS), self.route, None))
            if route is not None:
                self.vantage, self.points = point, route
                self.moves += k + 1
                return
        self.moves += 1

    def move(self, pose: Pose2) -> bool:
        """Follows the route to the vantage point, facing the basket; False once there.

        A red ball seen on the way plans the route again; with none clear, it stops moving
        and searches from where it is.
        """
        route, vantage = self.route, self.vantage
        if vantage is None or distance(pose.xy, vantage) <= self.search.vantage_reach_m:
            return False
        while len(self.points) > 1 and distance(pose.xy, self.points[0]) <= route.waypoint_m:
            self.points = self.points[1:]
        if path_blocked((pose.xy, *self.points), self.reds(pose), route.blocked_m):
            way = route_to_look(pose, vantage, self.reds(pose), self.arena, route,
                                blues_kept_off(self.bb.get(BALLS), route, None))
            if way is None:
                return False
            self.points = way
        forward, left, turn = steer(self.cal, route, pose, self.points[0], self.basket)
        scale = self.search.vantage_speed / max(route.speed, 1e-9)
        self.drive(forward=forward * scale, left=left * scale, turn=turn)
        self.feedback_message = f"to look from ({vantage[0]:.1f}, {vantage[1]:+.1f})"
        return True

    def update(self) -> Status:
        """Turns, slowing down; after a full search, moves to a vantage point and turns again."""
        pose = self.bb.get(POSE)
        if self.vantage is not None and pose is not None and self.move(Pose2(*pose)):
            return Status.RUNNING
        if self.vantage is not None:  # there (or no way on): search again from here
            self.vantage, self.turned, self.last = None, 0.0, self.now
        if self.step():
            return Status.RUNNING
        if pose is not None:
            self.choose(Pose2(*pose))
        self.turned, self.last = 0.0, self.now
        self.feedback_message = "no green ball: to a vantage point" if self.vantage else \
            "no green ball, no vantage point clear of red balls: searching again here"
        return Status.RUNNING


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
