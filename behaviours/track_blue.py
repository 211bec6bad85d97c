"""TrackBlue: drive onto a blue ball, turning to face it and correcting sideways; push it in.

The ball to line up with is the nearest in the corridor ahead, else the most central
(``pick_target``). Far off, the robot curves toward it (a turn in proportion to its
bearing) while sideways corrections close the offset; close in, it stops turning and lines
up sideways only; then a forced push takes it in, following the ball model's ball once it
is too near to be seen (dead-reckoned, without a model), and counting it held only when
the model says the mouth took it in.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from corral.behaviours.algorithms.balls import IN, BallEstimate, on_floor
from corral.behaviours.algorithms.intake import push_speed_mps
from corral.behaviours.algorithms.pickups import Held
from corral.behaviours.algorithms.targets import pick_target
from corral.behaviours.base import MissionBehaviour, clamp
from corral.behaviours.blackboard import (
    BALLS,
    COLLECTED,
    CONTACTS,
    DRIVE_GAINS,
    GAINS_SIGMA,
    HELD,
    PLAN,
    POSE,
    PUSH_LEFT,
    PUSHING,
    RESPONSE_ERROR,
    SENT,
    SKIPPED,
    TAKEN,
)
from corral.behaviours.drive import DriveCalibration, Odometry
from corral.behaviours.plan import stage_done
from corral.behaviours.settings import (
    ArenaSettings,
    BallSettings,
    IntakeSettings,
    MarginSettings,
    TrackSettings,
)
from corral.perception.geometry import IDENTITY, Point, Pose2, from_frame, rotate, to_frame
from corral.perception.observation import Ball


class TrackBlue(MissionBehaviour):
    """RUNNING while approaching or pushing; SUCCESS once the stage has all its balls.

    RUNNING while approaching or pushing; each push the model says went in counts one ball
    collected (one that ended with the ball just ahead pushes again, ``repushes`` times),
    and it is SUCCESS once stage ``index`` has all its balls (a ball on the way first).
    Lining up near the ball that has not centred it within ``band_near_m`` after
    ``line_up_s`` (a red ball beside it that the filters keep the body off) pushes once it
    is within ``line_up_band_m``, still inside the mouth.
    FAILURE when this tick's Observation shows no blue ball. Before the push it steers only
    by the current Observation; during the push it strafes onto the model's ball where it
    will be met (without the model: the pushed ball, dead-reckoned from the commands sent).
    """

    reads = (COLLECTED, PLAN, SKIPPED, DRIVE_GAINS, GAINS_SIGMA, PUSH_LEFT, SENT, POSE, TAKEN,
             RESPONSE_ERROR, HELD, BALLS, CONTACTS)
    writes = (COLLECTED, PUSHING, PUSH_LEFT, TAKEN, HELD)

    def __init__(self, index: int, track: TrackSettings, drive: DriveCalibration,
                 arena: ArenaSettings, start: Pose2 = IDENTITY,
                 margins: MarginSettings | None = None, balls: BallSettings | None = None,
                 intake: IntakeSettings | None = None) -> None:
        """``margins``: the push's account of the ball is held to k σ (None: to its mean).

        ``balls``: the ball model's settings; with them the push follows the model's ball
        and counts it held only when the model says the mouth took it in. ``intake``: the
        push meets the ball no faster than the roller takes it reliably (None: push_speed),
        and a take-in counts as seen in only when the roller's learned reliability allows.
        """
        super().__init__(f"TrackBlue {index + 1}")
        self.index, self.track, self.cal, self.start = index, track, drive, start
        self.arena = arena  # the mouth's geometry
        self.margins, self.balls = margins, balls
        self.ball_id: int | None = None  # the pushed ball's track in the model
        self.in_until: float | None = None  # the model's ball went in: push on until then
        self.repushed = 0  # pushes of this stage that ended with the model's ball not in
        self.blind = [0.0, 0.0, 0.0]  # since last seen: |forward|, |left|, |turn| × range, m
        self.push_until: float | None = None
        self.locked: tuple[float, float] | None = None
        self.pushed: Point | None = None  # the pushed ball, dead-reckoned once out of view
        self.last_seen: Point | None = None  # ... and where the camera saw it last
        self.lining_since: float | None = None
        self.odometry = Odometry(drive)
        self.intake = intake
        self.push_command = track.push_speed  # this push's forward command

    def initialise(self) -> None:
        """Resumes a push that a halt interrupted."""
        left = self.bb.get(PUSH_LEFT)  # a push halted by the guard goes on where it stopped
        self.push_until = None if left is None else self.now + left
        self.locked = None
        self.pushed = self.last_seen = None
        self.blind = [0.0, 0.0, 0.0]
        self.lining_since = None  # when lining up before the push began
        self.in_until = None

    @property
    def stage(self) -> str:  # type: ignore[override]  # by phase: the base has a constant
        """The push once it has begun, else the approach."""
        return "approach" if self.push_until is None else "push"

    def mark_taken(self) -> None:
        """Marks the planned ball nearest the mouth as taken in, if near enough.

        The planned ball nearest the mouth, if near enough, is in: later stages and the
        landmarks leave it out, whichever stage it was planned for.
        """
        plan, pose = self.bb.get(PLAN), self.bb.get(POSE)
        if plan is None or pose is None:
            return
        mouth = from_frame((self.arena.mouth_x_m, 0.0), pose[:2], pose[2])
        taken = self.bb.get(TAKEN)
        near = [(math.dist(mouth, from_frame(t, self.start[:2], self.start[2])), k)
                for k, t in enumerate(plan.targets) if k not in taken]
        if near and min(near)[0] <= self.track.taken_m:
            self.bb.set(TAKEN, (*taken, min(near)[1]))

    def hold(self, ball: BallEstimate | None) -> None:
        """Counts the pushed ball held, where the mouth took it in (WatchPickups checks it).

        With the model's ball, the pick-up is seen (``sure``) when the model's account puts
        it inside the mouth at its ``in_sigmas``. Without, when the camera last saw the ball
        in front of the mouth, within ``sure_band_m`` of its middle, just before it left the
        view; a ball lost from view farther off or aside may have been brushed away.
        """
        pose, track, last = self.bb.get(POSE), self.track, self.last_seen
        if pose is None:
            return
        place = from_frame((self.arena.mouth_x_m, 0.0), pose[:2], pose[2])
        learned = self.bb.get(CONTACTS)
        belief = None if learned is None else learned.intake
        if ball is not None and self.balls is not None:
            sure = ball.state == IN and ball.in_doubt_m <= self.arena.mouth_half_width_m
            if sure and belief is not None and self.intake is not None and \
                    ball.in_speed is not None:  # nothing can see a refused ball just ahead
                sure = belief.believed(ball.in_speed, self.intake.unseen_refused) >= \
                    self.intake.believe
        else:
            sure = last is not None and last[0] <= track.sure_within_m and \
                abs(last[1]) <= track.sure_band_m and self.pushed is not None and \
                abs(self.pushed[1]) + self.doubt()[1] <= track.sure_band_m
        self.bb.set(HELD, (*self.bb.get(HELD), Held(place, sure, self.now,
                                                     None if ball is None or ball.state != IN
                                                     else ball.id)))

    def model_ball(self) -> BallEstimate | None:
        """The pushed ball as the model holds it now (None: no model, or it lost the ball)."""
        if self.balls is None or self.ball_id is None:
            return None
        return next((b for b in self.bb.get(BALLS) if b.id == self.ball_id), None)

    def find_in_model(self, ball: Ball) -> int | None:
        """The model's track of ``ball`` (robot frame), the nearest blue one on the floor."""
        pose = self.bb.get(POSE)
        if self.balls is None or pose is None:
            return None
        at = from_frame(ball.xy, pose[:2], pose[2])
        near = [(math.dist(b.xy, at), b.id) for b in on_floor(self.bb.get(BALLS), "blue")]
        near = [n for n in near if n[0] <= self.track.lock_m]
        return min(near)[1] if near else None

    def aim(self, ball: BallEstimate, pose: Pose2) -> float:
        """Where across the mouth the model's ball will be when the mouth reaches it, m.

        Its place now, plus the drift its roll adds by then (a ball rolling sideways is
        met where it will be, not where it is).
        """
        rel = to_frame(ball.xy, pose[:2], pose[2])
        self.pushed = rel
        _, vy = rotate((ball.vx, ball.vy), -pose[2])
        reach = max(0.0, rel[0] - self.arena.mouth_x_m) / self.ground_speed()
        tau = ball.roll_time_s
        return rel[1] + vy * tau * (1.0 - math.exp(-reach / tau))

    def ground_speed(self) -> float:
        """The push's speed over the floor, m/s, at the learned gain."""
        return self.push_command * self.cal.forward_full_mps * self.bb.get(DRIVE_GAINS)[0]

    def intake_command(self) -> float:
        """The push's forward command: ``push_speed``, or slower where the roller refused.

        The fastest meeting speed the learned reliability allows (``intake.want``).
        """
        learned, full = self.bb.get(CONTACTS), self.track.push_speed
        if learned is None or self.intake is None:
            return full
        top = full * self.cal.forward_full_mps * self.bb.get(DRIVE_GAINS)[0]
        return full * push_speed_mps(learned, self.intake.want, top) / top

    def doubt(self) -> tuple[float, float]:
        """K σ of the pushed ball's place, ahead and aside, from the drive's doubt since seen.

        Each gain's σ (the pose filter's) times the motion made since the camera last saw
        the ball (a turn by the ball's range then): a weak or a slow-responding drive leaves
        the ball farther out, or aside, than the commands say.
        """
        if self.margins is None:
            return 0.0, 0.0
        sf, sl, st = self.bb.get(GAINS_SIGMA) or (0.0, 0.0, 0.0)
        k = self.margins.sigmas
        return (k * sf * self.blind[0], k * math.hypot(sl * self.blind[1], st * self.blind[2]))

    def follow(self) -> float:
        """The sideways command that keeps the pushed ball on the mouth's centre.

        The model's ball where it will be met, if the model holds it; else where it is
        seen while in view, then where the motion since puts it (a turn still dying out, or
        a sideways drift, moves it off the mouth after the camera lost it).
        """
        track, ball, pose = self.track, self.model_ball(), self.bb.get(POSE)
        # every tick, the model's ball or not: each step is then this tick's motion alone,
        # and the dead-reckoned ball is current when the model's goes in or is lost
        dx, dy, dyaw = self.odometry(self.now, self.bb.get(SENT), self.bb.get(DRIVE_GAINS),
                                     self.cal.response_s(self.bb.get(RESPONSE_ERROR)))
        if ball is not None and ball.state != IN and pose is not None:
            return clamp(track.lateral_gain_per_m * self.aim(ball, Pose2(*pose)),
                         track.max_lateral)
        if self.pushed is None:
            return 0.0
        pushed = self.pushed = to_frame(self.pushed, (dx, dy), dyaw)
        self.blind = [self.blind[0] + abs(dx), self.blind[1] + abs(dy),
                      self.blind[2] + abs(dyaw) * max(0.0, pushed[0])]
        seen = [b for b in self.obs.blue if b.x <= track.near_m
                and math.dist(b.xy, pushed) <= track.lock_m]
        if seen:  # only the ball being pushed: one farther on would pull the mouth off it
            pushed = self.pushed = self.last_seen = min(
                seen, key=lambda b: math.dist(b.xy, pushed)).xy
            self.blind = [0.0, 0.0, 0.0]
        return clamp(track.lateral_gain_per_m * pushed[1], track.max_lateral)

    def choose(self) -> Ball | None:
        """The ball to steer by: the target, or the one tracked last tick if still near.

        The target (see :func:`pick_target`), or the ball tracked last tick if it is still
        seen near where it was. Only the current position is used to steer.
        """
        blues, locked = self.obs.blue, self.locked
        ahead = [b for b in blues if abs(b.y) <= self.track.corridor_m]
        if not ahead and locked is not None:
            near = min(blues, key=lambda b: math.dist(b.xy, locked), default=None)
            if near is not None and math.dist(near.xy, locked) <= self.track.lock_m:
                return near
        return pick_target(blues, self.track.corridor_m)

    def terminate(self, new_status: Status) -> None:
        """Ends the push flag, however the behaviour ends."""
        self.bb.set(PUSHING, False)

    def push_time(self, distance: float) -> float:
        """Seconds that ``distance`` of push takes at ``push_speed`` and the learned gain."""
        return max(0.0, distance) / self.ground_speed()

    def begin_push(self, at: Point, message: str) -> None:
        """Starts the forced push of the ball at ``at`` (robot frame): its time, its flags."""
        track = self.track
        self.push_command = self.intake_command()
        distance = at[0] - self.arena.mouth_x_m + track.push_past_m
        self.push_until = self.now + track.push_patience * self.push_time(distance) + \
            self.cal.run_on_s(self.bb.get(RESPONSE_ERROR))
        self.bb.set(PUSHING, True)
        self.bb.set(PUSH_LEFT, self.push_until - self.now)
        self.pushed, self.odometry = at, Odometry(self.cal, self.now, self.bb.get(SENT))
        self.last_seen, self.blind = at, [0.0, 0.0, 0.0]
        self.feedback_message = f"{message} {distance:.2f} m"

    def again(self, ball: BallEstimate) -> bool:
        """Pushes again at the model's ball when the push ended with it just ahead, not in.

        Beside the mouth the front face shoves it along: strafing onto it there takes it in.
        """
        pose, track = self.bb.get(POSE), self.track
        if pose is None:
            return False
        rel = to_frame(ball.xy, pose[:2], pose[2])
        if not (0.0 < rel[0] <= track.near_m and abs(rel[1]) <= track.corridor_m):
            return False
        self.begin_push(rel, "the push ended with the ball not in: again at the model's ball,")
        return True

    def push_step(self, push_until: float) -> Status:
        """One tick of the forced push, due to end at ``push_until``: on, or ended.

        Ended: held by the model's account, or not.
        """
        track = self.track
        left = self.follow()  # also dead-reckons the pushed ball
        ball = self.model_ball()
        if ball is None:
            taken_in = self.pushed is not None and \
                self.pushed[0] + self.doubt()[0] <= self.arena.mouth_x_m - track.push_past_m
        else:  # the model's account: in, then pushed on past the roller
            if ball.state == IN and self.in_until is None:
                self.in_until = self.now + self.push_time(track.push_past_m)
            taken_in = self.in_until is not None and self.now >= self.in_until
        if taken_in or self.now >= push_until:
            self.bb.set(PUSHING, False)
            self.bb.set(PUSH_LEFT, None)
            self.push_until = self.in_until = None
            self.drive()
            if ball is not None and ball.state != IN and self.repushed < track.repushes:
                self.repushed += 1  # beside the mouth by the model: not held
                if not self.again(ball):
                    self.feedback_message = "the push ended with the ball not in"
                return Status.RUNNING
            self.repushed = 0
            collected = self.bb.get(COLLECTED) + 1
            self.bb.set(COLLECTED, collected)
            self.mark_taken()
            self.hold(ball)
            done = stage_done(self.bb.get(PLAN), self.index, collected, self.bb.get(SKIPPED))
            return Status.SUCCESS if done else Status.RUNNING
        self.bb.set(PUSHING, True)  # a halt resumes with the time the rest should take
        self.bb.set(PUSH_LEFT, push_until - self.now if self.pushed is None else
                    self.push_time(self.pushed[0] - self.arena.mouth_x_m + track.push_past_m))
        off = ball is not None and self.pushed is not None and \
            abs(self.pushed[1]) > track.band_near_m  # not yet on the mouth: creep, strafing
        self.drive(forward=min(track.repush_speed, self.push_command) if off else
                   self.push_command, left=left)
        return Status.RUNNING

    def update(self) -> Status:
        """Approaches the target ball with sideways corrections, then pushes it in."""
        track = self.track
        if self.push_until is not None:
            return self.push_step(self.push_until)
        ball = self.choose()
        if ball is None:
            self.locked = None
            return Status.FAILURE
        self.locked = ball.xy
        band = track.band_far_m if ball.x > track.far_m else track.band_near_m
        left = 0.0 if abs(ball.y) <= band else clamp(track.lateral_gain_per_m * ball.y,
                                                     track.max_lateral)
        if ball.x > track.near_m:
            self.lining_since = None
        elif self.lining_since is None:
            self.lining_since = self.now
        lined_up = track.band_near_m if self.lining_since is None or \
            self.now - self.lining_since < track.line_up_s else track.line_up_band_m
        if ball.x <= track.near_m and abs(ball.y) <= lined_up:
            self.begin_push(ball.xy, "push")
            self.ball_id = self.find_in_model(ball)
            self.drive(forward=self.push_command)
            return Status.RUNNING
        speed = track.far_speed if ball.x > track.far_m else track.medium_speed
        if abs(ball.y) > band:  # slow enough that the sideways correction ends by near_m
            speed = min(speed, track.max_lateral * max(0.0, ball.x - track.near_m) / abs(ball.y))
        turn = 0.0
        if ball.x <= track.near_m:
            speed = 0.0  # close but off to the side: line up first
        else:  # the curve: facing the ball as it closes in lines the mouth up sooner
            turn = clamp(track.turn_gain * math.atan2(ball.y, ball.x), track.max_turn)
        self.drive(forward=speed, left=left, turn=turn)
        self.feedback_message = f"ball at ({ball.x:.2f}, {ball.y:+.2f})"
        return Status.RUNNING
