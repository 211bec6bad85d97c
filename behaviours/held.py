"""Knowing which balls it holds: WatchPickups keeps the account, CheckPickup looks.

A push that ends counts its ball held (TrackBlue adds where the mouth took it in to
``/mission/held``, and whether the camera saw it go in). WatchPickups checks one it did
not see: a blue ball seen on the floor near that place soon after was not taken in, so it
leaves ``/mission/held`` for ``/mission/missing``, as does one whose take-in the ball
model has since refuted (a refused ball seen), where it is kept where it is seen (a
ball that rolled) and dropped once the camera looks at its place and does not see it.
CheckPickup backs off to look at a pick-up the camera did not see go in. Home waits for
AllHeld (behaviours/progress.py); before that the rest is fetched (SearchFromVantage, in
behaviours/search.py).
"""

from __future__ import annotations

import dataclasses
import math

from py_trees.common import Status

from corral.behaviours.algorithms.balls import IN, on_floor
from corral.behaviours.algorithms.pickups import Held
from corral.behaviours.base import MissionBehaviour
from corral.behaviours.blackboard import (
    BALLS,
    COLLECTED,
    DELIVERED,
    HELD,
    HOMEWARD,
    MISSING,
    PLAN,
    POSE,
    SKIPPED,
    TAKEN,
)
from corral.behaviours.plan import planned_left, stage_done
from corral.behaviours.settings import (
    FetchSettings,
    MemorySettings,
)
from corral.behaviours.view import Watch, in_view, looks_at
from corral.perception.geometry import Point, Pose2, distance


class WatchPickups(MissionBehaviour):
    """Always SUCCESS; on each new frame, checks recent unsure pick-ups and the balls missing.

    A pick-up seen (``sure``) is not undone by a ball seen near it: measured on tuning
    arenas 0-199 (varied), all 9 such refutations were wrong (another ball, or a pose
    error), and each cost a vantage search.
    """

    commands = False  # gathers data: never moves the robot
    reads = (HELD, MISSING, POSE, PLAN, TAKEN, BALLS, COLLECTED, SKIPPED, HOMEWARD, DELIVERED)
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
        room = max(0, self.expected - self.bb.get(DELIVERED) - on_floor)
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
        model = {b.id: b for b in self.bb.get(BALLS)}
        for h in [h for h in held if h.ball in model and model[h.ball].state != IN]:
            held.remove(h)  # the model's take-in refuted: the ball is on the floor again
            missing.append(model[h.ball].xy)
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
    turns to face its place if it is aside (a look resumed after a halt, far from it), backs
    straight off until the place is ``look_from_m`` ahead (where the camera sees a ball on
    the floor), and watches ``look_frames`` frames. WatchPickups takes a ball seen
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
        self.began, self.watch = 0.0, Watch()

    def confirm(self, h: Held, looked: bool) -> None:
        """Marks ``h`` sure; ``looked``: the camera watched its place and saw no ball."""
        self.bb.set(HELD, tuple(dataclasses.replace(x, sure=True, looked=looked) if x == h else x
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
            self.checking, self.began, self.watch.frames = h, now, 0
        rel = pose.relative(h.place)
        looking = looks_at(rel, fetch.look_from_m, self.memory.half_fov_deg)
        frames = self.watch.see(looking, self.obs)
        if frames >= fetch.look_frames or now - self.began > fetch.check_s:
            self.confirm(h, looked=frames >= fetch.look_frames)
            self.feedback_message = "not on the floor: held"
            return Status.SUCCESS
        bearing = math.atan2(rel[1], rel[0])
        if abs(bearing) > math.radians(self.memory.half_fov_deg):  # aside or behind: face it
            self.drive(turn=math.copysign(fetch.check_speed, bearing))
            self.feedback_message = "turning to look at the pick-up"
            return Status.RUNNING
        self.drive(forward=0.0 if looking else -fetch.check_speed)
        self.feedback_message = "looking at the pick-up" if looking else \
            "backing off to look at the pick-up"
        return Status.RUNNING
