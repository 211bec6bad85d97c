"""ModelBalls: the ball model fed by the pose, the frames and the commands.

Each tick the model rolls its rolling balls on, then lets the body (where the pose puts
it) push or take in the balls it meets; on each new frame it folds in the balls seen. A
ball the camera should see and does not, for ``miss_frames`` frames (``red_miss_frames``
for red ones), is not there; one seen in fewer than ``memory.trust_frames`` frames is
forgotten ``memory.doubt_s`` after it was last seen (a false blob). The survey's red
balls, where the pose puts them, fill what no track holds, and red balls farther than
``memory.forget_m`` are dropped (the survey refills them when they matter). Planned
balls are tagged with their plan index as their track is found near the surveyed place,
so each leg goes where the model says its ball is.

It writes the model (``/mission/balls``) and, for the decisions that keep off red balls,
the red ones near the body in its frame (``/perception/red_memory``): one place for each
ball.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from corral.behaviours.algorithms.balls import (
    IN,
    BallModel,
    Body,
    on_floor,
    pose_share,
    sighting_noise,
)
from corral.behaviours.algorithms.walls import gap, walls
from corral.behaviours.base import MissionBehaviour
from corral.behaviours.blackboard import (
    BALLS,
    LANDMARKS,
    PLAN,
    POSE,
    POSE_COV,
    POSE_FIX,
    RED_MEMORY,
    SENT,
    SURVEY,
    TAKEN,
)
from corral.behaviours.settings import (
    ArenaSettings,
    BallSettings,
    LocaliseSettings,
    MemorySettings,
)
from corral.behaviours.view import in_view
from corral.perception.geometry import Pose2, from_frame


def mouth_open(cmd: object) -> bool:
    """The lift down and the roller taking in: the mouth takes a ball it covers."""
    return getattr(cmd, "lift", 0.0) < 0.5 and getattr(cmd, "roller", 0.0) < 0.5


class ModelBalls(MissionBehaviour):
    """Always SUCCESS; writes ``/mission/balls`` and ``/perception/red_memory``."""

    commands = False  # gathers data: never moves the robot
    reads = (POSE, POSE_COV, POSE_FIX, SENT, LANDMARKS, PLAN, TAKEN, SURVEY)
    writes = (BALLS, RED_MEMORY)

    def __init__(self, balls: BallSettings, memory: MemorySettings, localise: LocaliseSettings,
                 arena: ArenaSettings, match_m: float, ball_radius_m: float,
                 name: str = "Model the balls") -> None:
        """``match_m``: a surveyed ball's track is this near its surveyed place.

        ``ball_radius_m``: the balls' radius (the detector's diameter, halved).
        """
        super().__init__(name)
        self.settings, self.memory, self.localise, self.arena = balls, memory, localise, arena
        self.match_m = match_m
        self.model = BallModel(balls, Body.of(arena, ball_radius_m))
        self.last_frame: int | None = None
        self.last_t: float | None = None

    def sight(self, pose: Pose2) -> None:
        """Folds in this frame's balls; those that should have been seen and were not miss."""
        obs, model, now, memory = self.obs, self.model, self.now, self.memory
        cov = self.bb.get(POSE_COV)
        seen = set()
        for colour, balls in (("blue", obs.blue), ("red", obs.red)):
            for ball in balls:
                p = pose.apply(ball.xy)
                if not self.inside(p):
                    continue  # beyond a wall: not a ball of this arena (a blob, or the pose)
                R = sighting_noise(self.localise.sigma_at(math.hypot(*ball.xy)))
                part = pose_share(pose, cov, ball.xy)
                near = [m for m in model.matches(colour, p, R, part) if m[1].id not in seen]
                if near:
                    model.update(near[0][1], p, R, part, now)
                    seen.add(near[0][1].id)
                else:
                    seen.add(model.new_track(colour, p, R, part, now).id)
        kept = []
        for tr in model.tracks:
            rel = pose.relative(tr.xy)
            if tr.state != IN and tr.id not in seen and in_view(memory, rel):
                tr.misses += 1
            limit = self.settings.red_miss_frames if tr.colour == "red" else \
                self.settings.miss_frames
            doubtful = tr.frames < memory.trust_frames and now - tr.seen_at > memory.doubt_s
            far_red = tr.colour == "red" and math.hypot(*rel) > memory.forget_m
            if tr.state == IN or not (tr.misses >= limit or doubtful or far_red):
                kept.append(tr)
        model.tracks = kept
        self.fill(pose)

    def inside(self, p: tuple[float, float]) -> bool:
        """True when world point ``p`` lies inside the walls, or within ``seen_beyond_m``."""
        return min(gap(w, [p]) for w in walls(self.arena)) >= -self.arena.seen_beyond_m

    def fill(self, pose: Pose2) -> None:
        """The survey's red balls where no track holds one, as the survey saw them.

        Their place is the survey's (from the known start, refined by agreeing fixes), so a
        pose fix does not carry them: they were seen when the survey was made.
        """
        memory, model = self.memory, self.model
        cov, survey = self.bb.get(POSE_COV), self.bb.get(SURVEY)
        surveyed_at = None if survey is None else survey.stamp
        for colour, x, y in self.bb.get(LANDMARKS):
            rel = pose.relative((x, y))
            if colour != "red" or math.hypot(*rel) > memory.forget_m or in_view(memory, rel):
                continue
            if all(math.dist(tr.xy, (x, y)) > memory.landmark_match_m
                   for tr in model.tracks if tr.colour == "red"):
                R = sighting_noise(self.localise.sigma_at(math.hypot(*rel)))
                model.new_track("red", (x, y), R, pose_share(pose, cov, rel), self.now,
                                frames=memory.trust_frames, seen_at=surveyed_at)

    def tag(self) -> None:
        """Gives each planned ball not yet taken in the track found near its surveyed place."""
        plan = self.bb.get(PLAN)
        if plan is None:
            return
        start, taken = self.arena.start, self.bb.get(TAKEN)
        tagged = {tr.target for tr in self.model.tracks if tr.target is not None}
        for k, t in enumerate(plan.targets):
            if k in taken or k in tagged:
                continue
            place = from_frame(t, start[:2], start[2])
            free = [tr for tr in self.model.tracks if tr.colour == "blue" and tr.target is None
                    and tr.state != IN and math.dist(tr.xy, place) <= self.match_m]
            if free:
                min(free, key=lambda tr: math.dist(tr.xy, place)).target = k

    def update(self) -> Status:
        """Rolls the balls on, lets the body act on them, folds in the new frame."""
        pose, now = self.bb.get(POSE), self.now
        dt = 0.0 if self.last_t is None else now - self.last_t
        self.last_t = now
        if pose is None:
            self.feedback_message = "no pose yet"
            return Status.SUCCESS
        pose = Pose2(*pose)
        self.model.predict(dt)
        fix = self.bb.get(POSE_FIX)
        if fix is not None:  # what the wrong pose placed moves with its correction
            before, after = fix
            self.model.carry(before, after, since=now - self.settings.carry_s)
        self.model.touch(pose, dt, mouth_open(self.bb.get(SENT)), now, self.bb.get(POSE_COV))
        if self.obs is not None and self.obs.frame != self.last_frame:
            self.last_frame = self.obs.frame
            self.sight(pose)
        self.tag()
        balls = self.model.estimates()
        self.bb.set(BALLS, balls)
        reds = (pose.relative(b.xy) for b in on_floor(balls, "red"))
        self.bb.set(RED_MEMORY, tuple(p for p in reds if math.hypot(*p) <= self.memory.forget_m))
        floor = sum(b.state != IN for b in balls)
        self.feedback_message = f"{floor} balls on the floor, {len(balls) - floor} taken in"
        return Status.SUCCESS
