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

A take-in the model predicts is a hypothesis: a blue ball seen where the model keeps
none, near where the mouth took one in, refutes it, and the roller's reliability at the
speed it met the ball is learned from that (``/mission/contacts``); one not refuted in
``intake.settle_s`` counts softly as taken. The mouth takes balls in only once the lift,
told down, has had its travel time.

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
from corral.behaviours.algorithms.intake import Contacts, IntakeBelief
from corral.behaviours.algorithms.walls import gap, walls
from corral.behaviours.base import MissionBehaviour
from corral.behaviours.blackboard import (
    BALLS,
    CONTACTS,
    DELIVERED,
    DRIVE_GAINS,
    HELD,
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
from corral.behaviours.drive import DriveCalibration
from corral.behaviours.settings import (
    ArenaSettings,
    BallSettings,
    IntakeSettings,
    LocaliseSettings,
    MemorySettings,
)
from corral.behaviours.view import in_view
from corral.perception.geometry import Pose2, from_frame


def mouth_open(cmd: object) -> bool:
    """The lift told down and the roller taking in: the mouth takes a ball it covers."""
    return getattr(cmd, "lift", 0.0) < 0.5 and getattr(cmd, "roller", 0.0) < 0.5


class ModelBalls(MissionBehaviour):
    """Always SUCCESS; writes ``/mission/balls`` and ``/perception/red_memory``."""

    commands = False  # gathers data: never moves the robot
    reads = (POSE, POSE_COV, POSE_FIX, SENT, LANDMARKS, PLAN, TAKEN, SURVEY, DRIVE_GAINS, HELD,
             DELIVERED)
    writes = (BALLS, RED_MEMORY, CONTACTS)

    def __init__(self, balls: BallSettings, memory: MemorySettings, localise: LocaliseSettings,
                 arena: ArenaSettings, intake: IntakeSettings, drive: DriveCalibration,
                 match_m: float, ball_radius_m: float, expected: int,
                 name: str = "Model the balls") -> None:
        """``match_m``: a surveyed ball's track is this near its surveyed place.

        ``ball_radius_m``: the balls' radius (the detector's diameter, halved); ``expected``:
        the blue balls the arena holds; ``intake``: the roller's prior and how a take-in is
        refuted; ``drive``: the speed a command gives.
        """
        super().__init__(name)
        self.settings, self.memory, self.localise, self.arena = balls, memory, localise, arena
        self.intake, self.cal = intake, drive
        self.match_m, self.expected = match_m, expected
        self.model = BallModel(balls, Body.of(arena, ball_radius_m))
        self.belief = IntakeBelief.prior(intake)
        self.refused: list[tuple[float, float]] = []  # (when, the speed met at): refutations
        self.counted: set[tuple[int, float | None]] = set()  # take-ins learned from
        self.last_frame: int | None = None
        self.last_t: float | None = None
        self.down_since = -math.inf  # when the lift was last told down (down from the start)
        self.delivered = 0  # the balls the releases have let go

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

    def refute(self) -> None:
        """Take-ins refuted by a blue ball seen where the model keeps none, near where in.

        A track born after a take-in, seen in ``memory.trust_frames`` frames (not a blob),
        within ``intake.refute_m`` of where the mouth took that ball in, and no older floor
        ball as near (that one, moved), while the model holds every blue ball the arena has
        (else it may be one the model lost), is the refused ball: the take-in's track goes back
        to the floor there, and the refusal is learned at the speed the mouth met it.
        """
        model, within = self.model, self.intake.refute_m
        for new in [t for t in model.tracks if t.colour == "blue" and t.state != IN
                    and t.frames >= self.memory.trust_frames]:
            near = [(math.dist(t.in_place, new.xy), t) for t in model.tracks if t.state == IN
                    and t.in_place is not None and t.in_at is not None
                    and new.born > t.in_at and math.dist(t.in_place, new.xy) <= within]
            older = [t for t in model.tracks if t is not new and t.colour == "blue"
                     and t.state != IN and t.born < new.born
                     and math.dist(t.xy, new.xy) <= within]
            others = sum(1 for t in model.tracks if t is not new and t.colour == "blue"
                         and (t.state == IN or t.frames >= self.memory.trust_frames))
            if not near or older or others < self.expected:
                continue  # a ball the model lost (dropped unseen, or moved) may be this one
            tr = min(near, key=lambda n: n[0])[1]
            if tr.in_speed is not None:
                self.belief = self.belief.observe(tr.in_speed, 0.0)
                self.refused.append((self.now, tr.in_speed))
                self.counted.add((tr.id, tr.in_at))
            tr.m, tr.P, tr.pose_part = new.m.copy(), new.P.copy(), new.pose_part.copy()
            tr.state, tr.in_at, tr.in_speed, tr.in_place = new.state, None, None, None
            tr.seen_at, tr.frames, tr.misses, tr.moved_at = new.seen_at, new.frames, 0, self.now
            tr.rolled = list(new.rolled)
            model.tracks.remove(new)

    def let_go(self) -> None:
        """The balls taken in leave the model once the release has let them go."""
        delivered = self.bb.get(DELIVERED)
        if delivered > self.delivered:
            self.model.tracks = [tr for tr in self.model.tracks if tr.state != IN]
        self.delivered = delivered

    def learn(self) -> None:
        """Each pick-up decided teaches the roller how often it takes balls in.

        A look that found it gone in counts one push in; one held unlooked, ``settle_s`` on
        with no refused ball seen, its soft count (P(in | not seen)). Each take-in once (by
        its track and time); a refutation counts at once (:meth:`refute`).
        """
        tracks = {tr.id: tr for tr in self.model.tracks}
        for h in self.bb.get(HELD):
            tr = tracks.get(h.ball) if h.ball is not None else None
            if tr is None or tr.state != IN or tr.in_speed is None or \
                    (tr.id, tr.in_at) in self.counted:
                continue
            if h.looked:
                self.belief = self.belief.observe(tr.in_speed, 1.0)
            elif h.sure and self.now - h.at >= self.intake.settle_s:
                self.belief = self.belief.observe(
                    tr.in_speed, self.belief.believed(tr.in_speed, self.intake.unseen_refused))
            else:
                continue
            self.counted.add((tr.id, tr.in_at))

    def mouth_takes(self) -> bool:
        """The mouth takes balls in: told open, and the lift down for its travel (+2 σ)."""
        sent = self.bb.get(SENT)
        if getattr(sent, "lift", 0.0) >= 0.5:
            self.down_since = math.inf
        elif self.down_since == math.inf:
            self.down_since = self.now
        travel = self.intake.lift_travel_s + 2 * self.intake.lift_travel_sigma_s
        return mouth_open(sent) and (self.down_since == -math.inf or
                                     self.now - self.down_since >= travel)

    def meet_speed(self) -> float:
        """The speed the mouth moves forward at, by the command sent and the learned gain."""
        return max(0.0, getattr(self.bb.get(SENT), "forward", 0.0)) * \
            self.cal.forward_full_mps * self.bb.get(DRIVE_GAINS)[0]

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
        self.model.touch(pose, dt, self.mouth_takes(), now, self.bb.get(POSE_COV),
                         self.meet_speed())
        if self.obs is not None and self.obs.frame != self.last_frame:
            self.last_frame = self.obs.frame
            self.sight(pose)
        self.refute()
        self.learn()
        self.let_go()
        self.tag()
        balls = self.model.estimates()
        self.bb.set(BALLS, balls)
        self.bb.set(CONTACTS, Contacts(self.belief, self.model.roll_time_s,
                                       self.model.roll_time_sigma))
        reds = (pose.relative(b.xy) for b in on_floor(balls, "red"))
        self.bb.set(RED_MEMORY, tuple(p for p in reds if math.hypot(*p) <= self.memory.forget_m))
        floor = sum(b.state != IN for b in balls)
        self.feedback_message = f"{floor} balls on the floor, {len(balls) - floor} taken in"
        return Status.SUCCESS
