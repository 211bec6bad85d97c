"""The ball model: each ball seen, where it is, how it rolls, how sure, and what the body does.

Every ball seen (blue and red) is a track in the world frame: position and velocity with a
4×4 covariance, resting or rolling. A rolling ball slows with a friction time constant
(speed × e^(-t/τ)); τ is learned from the sightings of balls seen rolling. A sighting's
noise is the detector's, growing with range, rotated into the world; the pose's own σ is
kept apart (``pose_part``, projected from the pose's covariance at the latest sighting),
because every sighting placed by one pose shares its error and averaging frames does not
shrink it. The reported covariance is their sum.

The model knows the body's outline and its mouth (as B-Human's model knows the feet): a
ball the outline overlaps is pushed out with it and set rolling (marked moved, its σ
grown by the contact's doubt); a ball the mouth covers with the lift down and the roller
taking in is taken in (``IN``): a hypothesis, which a blue ball seen where the model keeps
none, near where it went in, refutes (the roller refused it). Pure functions of the
inputs: the behaviour (behaviours/balls.py) feeds it the pose, the frames and the commands.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from corral.behaviours.settings import ArenaSettings, BallSettings
from corral.perception.geometry import Point, Pose2

RESTING, ROLLING, IN = "resting", "rolling", "in"
TAU_GRID = tuple(0.05 * 1.15 ** k for k in range(30))  # friction time constants tried, s
FIT_SIGHTINGS, FIT_SPAN_S, FIT_TRAVEL_M = 5, 0.15, 0.05
"""A roll teaches the friction only when seen this many times, over this long, this far: a
shorter look lets the detector's noise choose τ."""


@dataclass(frozen=True)
class Body:
    """The body's outline and mouth, robot frame, and the balls' radius: contacts' geometry.

    Each from its one account: ``behaviours.arena`` and the detector's ball diameter.
    """

    half_length: float
    half_width: float
    mouth_half_width: float
    mouth_depth: float
    ball_radius: float

    @classmethod
    def of(cls, arena: ArenaSettings, ball_radius_m: float) -> Body:
        """The body that ``arena`` describes, meeting balls of ``ball_radius_m``."""
        return cls(arena.body_length_m / 2, arena.body_width_m / 2, arena.mouth_half_width_m,
                   arena.mouth_depth_m, ball_radius_m)


@dataclass(frozen=True)
class BallEstimate:
    """One ball as the model holds it (``/mission/balls``): world frame, m and m/s."""

    id: int
    colour: str
    x: float
    y: float
    vx: float
    vy: float
    cov: tuple[tuple[float, float], tuple[float, float]]  # position, the pose's share in
    state: str  # RESTING, ROLLING or IN (taken in by the mouth)
    seen_at: float  # last sighting, mission clock s
    frames: int  # sightings
    moved_at: float | None  # when the body last pushed it (None: not since it was seen)
    target: int | None  # the plan's index of this ball (None: not a planned ball)
    in_at: float | None  # when the mouth took it in (None: on the floor)
    in_doubt_m: float  # how far off the mouth's middle it may have been (k σ), m
    roll_time_s: float  # the friction the model has learned: speed falls by e in this, s
    in_speed: float | None  # the speed the mouth met it at, taken in (None: on the floor), m/s

    @property
    def xy(self) -> Point:
        """Its place."""
        return (self.x, self.y)

    def stop(self) -> Point:
        """Where it comes to rest (a resting ball: where it is)."""
        return (self.x + self.vx * self.roll_time_s, self.y + self.vy * self.roll_time_s)


def on_floor(balls: tuple[BallEstimate, ...], colour: str) -> list[BallEstimate]:
    """The balls of ``colour`` the model has on the floor (not taken in)."""
    return [b for b in balls if b.colour == colour and b.state != IN]


@dataclass
class Track:
    """The model's state of one ball (mutable: the model's own)."""

    id: int
    colour: str
    m: np.ndarray  # x, y, vx, vy
    P: np.ndarray  # 4×4, the detector's and the motion's share
    pose_part: np.ndarray  # 2×2, the pose's share at the latest sighting
    state: str = RESTING
    seen_at: float = 0.0
    frames: int = 1
    misses: int = 0
    moved_at: float | None = None
    target: int | None = None
    in_at: float | None = None
    in_doubt_m: float = 0.0
    in_speed: float | None = None  # taken in: the speed the mouth met it at, m/s
    in_place: Point | None = None  # ... and where (world frame, m)
    born: float = 0.0  # when it was first seen, mission clock s
    rolled: list[tuple[float, float, float]] = field(default_factory=list)  # sightings rolling

    @property
    def xy(self) -> Point:
        """Its place."""
        return (float(self.m[0]), float(self.m[1]))

    def own(self, floor_m: float) -> np.ndarray:
        """The position's own covariance, never under ``floor_m``.

        Frames in a row err alike (the mount, the floor): the filter's own shrinking is
        not all to be believed.
        """
        return self.P[:2, :2] + np.eye(2) * max(0.0, floor_m * floor_m - min(self.P[0, 0],
                                                                             self.P[1, 1]))

    def cov(self, floor_m: float) -> np.ndarray:
        """The position's covariance: its own (floored) and the pose's share."""
        return self.own(floor_m) + self.pose_part


def sighting_noise(sigma_m: float) -> np.ndarray:
    """A sighting's covariance (world, 2×2) from the detector's σ at its range."""
    return np.eye(2) * sigma_m * sigma_m


def _cov2(cov: np.ndarray) -> tuple[tuple[float, float], tuple[float, float]]:
    """A 2 × 2 covariance as the blackboard's nested tuple."""
    return ((float(cov[0, 0]), float(cov[0, 1])), (float(cov[1, 0]), float(cov[1, 1])))


def pose_share(pose: Pose2, pose_cov: tuple[tuple[float, ...], ...] | None,
               rel: Point) -> np.ndarray:
    """The pose's covariance carried to a point ``rel`` (robot frame) it places: 2×2, world."""
    if pose_cov is None:
        return np.zeros((2, 2))
    c, s = math.cos(pose.yaw), math.sin(pose.yaw)
    # d(world point)/d(x, y, yaw): the yaw swings the point by its lever arm
    J = np.array([[1.0, 0.0, -s * rel[0] - c * rel[1]], [0.0, 1.0, c * rel[0] - s * rel[1]]])
    return J @ np.array(pose_cov) @ J.T


def fit_roll_time(rolled: list[tuple[float, float, float]]) -> float | None:
    """The friction time constant that best explains sightings of one rolling ball, s.

    p(t) = a + u e^(-(t - t0)/τ) on each axis: linear in a and u for each τ tried, so the τ
    of the least squares is found on a grid. None when the sightings are too few or too short.
    """
    if len(rolled) < FIT_SIGHTINGS or rolled[-1][0] - rolled[0][0] < FIT_SPAN_S:
        return None
    t = np.array([r[0] for r in rolled]) - rolled[0][0]
    xy = np.array([[r[1], r[2]] for r in rolled])
    if float(np.linalg.norm(xy[-1] - xy[0])) < FIT_TRAVEL_M:
        return None
    best, best_res = None, math.inf
    for tau in TAU_GRID:
        A = np.column_stack([np.ones_like(t), np.exp(-t / tau)])
        _, res, *_ = np.linalg.lstsq(A, xy, rcond=None)
        total = float(res.sum()) if res.size else math.inf
        if total < best_res:
            best, best_res = tau, total
    return best


class BallModel:
    """Every ball's track: predicted, sighted, pushed by the body, taken in."""

    def __init__(self, settings: BallSettings, body: Body) -> None:
        self.s, self.body = settings, body
        self.tracks: list[Track] = []
        self.next_id = 0
        self.roll_time_s = settings.roll_time_s
        self.roll_weight = settings.roll_prior_weight  # sightings-equivalent behind roll_time_s
        # the colours the body's predicted contacts move: a red ball the outline overlaps
        # means the pose or its place is wrong (the filters keep the body off it), and moving
        # it off the body would only say it is farther than it is
        self.pushable = ("blue",)

    @property
    def roll_time_sigma(self) -> float:
        """The learned friction's σ in log τ: one roll's, over √(the rolls, the prior's in)."""
        return self.s.roll_fit_sigma / math.sqrt(max(self.roll_weight, 1e-9))

    # -- motion ---------------------------------------------------------------------------
    def predict(self, dt: float) -> None:
        """Rolls every ball on by ``dt``, slowing by the friction; σ grows.

        A resting ball's speed is 0 give or take ``rest_speed_sigma_mps`` (the steady state
        of its own small wander), so sightings that show it moving unseen set it rolling.
        """
        if dt <= 0.0:
            return
        s, tau = self.s, self.roll_time_s
        decay = math.exp(-dt / tau)
        a = tau * (1.0 - decay)
        F = np.array([[1.0, 0.0, a, 0.0], [0.0, 1.0, 0.0, a],
                      [0.0, 0.0, decay, 0.0], [0.0, 0.0, 0.0, decay]])
        q = s.roll_accel_m2_s3
        rolling = q * np.array([[dt ** 3 / 3, 0, dt ** 2 / 2, 0], [0, dt ** 3 / 3, 0, dt ** 2 / 2],
                                [dt ** 2 / 2, 0, dt, 0], [0, dt ** 2 / 2, 0, dt]])
        v = (1.0 - decay * decay) * s.rest_speed_sigma_mps ** 2  # keeps its σ where it is
        resting = np.diag([s.rest_walk_m2_s * dt, s.rest_walk_m2_s * dt, v, v])
        for tr in self.tracks:
            if tr.state == IN:
                continue
            tr.m = F @ tr.m
            tr.P = F @ tr.P @ F.T + (rolling if tr.state == ROLLING else resting)
            if tr.state == ROLLING and math.hypot(tr.m[2], tr.m[3]) < s.rest_mps:
                self.rest(tr)

    def carry(self, before: Pose2, after: Pose2, since: float) -> None:
        """Moves the balls that the pose placed with its correction, ``before`` to ``after``.

        A ball on the floor last seen at or after ``since`` was placed by a pose that erred
        as ``before`` did: what the camera saw was where it lay from the body, so it keeps
        that place from the corrected pose (its speed turned with the heading).
        """
        c, s_ = math.cos(after[2] - before[2]), math.sin(after[2] - before[2])
        for tr in self.tracks:
            if tr.state == IN or tr.seen_at < since:
                continue
            x, y = after.apply(before.relative(tr.xy))
            vx, vy = tr.m[2], tr.m[3]
            tr.m = np.array([x, y, c * vx - s_ * vy, s_ * vx + c * vy])

    def rest(self, tr: Track) -> None:
        """The ball has stopped: velocity 0, known to be 0; its roll teaches the friction."""
        tau = fit_roll_time(tr.rolled)
        if tau is not None:  # a running mean in log τ, each roll one sighting's weight
            w = self.roll_weight
            self.roll_time_s = math.exp((w * math.log(self.roll_time_s) + math.log(tau)) / (w + 1))
            self.roll_weight = w + 1.0
        tr.rolled = []
        tr.state = RESTING
        tr.m[2:] = 0.0
        v = self.s.rest_speed_sigma_mps ** 2
        tr.P[2:, :] = 0.0
        tr.P[:, 2:] = 0.0
        tr.P[2, 2] = tr.P[3, 3] = v

    # -- sightings ------------------------------------------------------------------------
    def new_track(self, colour: str, p: Point, R: np.ndarray, pose_part: np.ndarray,
                  now: float, frames: int = 1, seen_at: float | None = None) -> Track:
        """A ball seen for the first time: resting where it was seen.

        ``seen_at``: when the sighting that placed it was made (None: ``now``); a ball
        placed from the survey was seen then, not by the pose of now.
        """
        P = np.zeros((4, 4))
        P[:2, :2] = R
        P[2, 2] = P[3, 3] = self.s.rest_speed_sigma_mps ** 2
        tr = Track(self.next_id, colour, np.array([p[0], p[1], 0.0, 0.0]), P, pose_part.copy(),
                   seen_at=now if seen_at is None else seen_at, frames=frames, born=now)
        self.next_id += 1
        self.tracks.append(tr)
        return tr

    def distance2(self, tr: Track, p: Point, R: np.ndarray, pose_part: np.ndarray) -> float:
        """The squared Mahalanobis distance of sighting ``p`` from track ``tr``."""
        d = np.array([p[0] - tr.m[0], p[1] - tr.m[1]])
        S = tr.own(self.s.frames_floor_m) + R + tr.pose_part + pose_part
        return float(d @ np.linalg.solve(S, d))

    def matches(self, colour: str, p: Point, R: np.ndarray, pose_part: np.ndarray
                ) -> list[tuple[float, Track]]:
        """The floor tracks of ``colour`` that sighting ``p`` may be, nearest first."""
        s, out = self.s, []
        for tr in self.tracks:
            if tr.colour != colour or tr.state == IN:
                continue
            near = math.dist(tr.xy, p)
            if near > 4 * s.match_m:
                continue
            d2 = self.distance2(tr, p, R, pose_part)
            if d2 <= s.gate ** 2 or near <= s.match_m:
                out.append((d2, tr))
        return sorted(out, key=lambda m: m[0])

    def update(self, tr: Track, p: Point, R: np.ndarray, pose_part: np.ndarray,
               now: float) -> None:
        """Folds sighting ``p`` (noise ``R``) into ``tr``: the Kalman update on its position.

        The track's own σ first grows by what the pose's σ grew since its last sighting:
        the drift since then lies between the two poses that placed it, so the newer sighting
        counts for more. A sighting far outside the track's σ (it moved unseen) sets it
        rolling with a wide velocity, so the next sightings measure its motion.
        """
        s = self.s
        grown = np.linalg.eigh(pose_part - tr.pose_part)  # the pose's doubt since it was placed
        tr.P[:2, :2] += grown[1] @ np.diag(np.maximum(grown[0], 0.0)) @ grown[1].T
        if tr.state == RESTING and self.distance2(tr, p, R, pose_part) > s.gate ** 2:
            tr.state = ROLLING
            tr.moved_at = now
            tr.P[2, 2] = tr.P[3, 3] = (s.roll_max_mps / 2) ** 2
            tr.P[:2, :2] += R * 4
        z = np.array(p)
        S = tr.P[:2, :2] + R
        K = tr.P[:, :2] @ np.linalg.inv(S)
        tr.m = tr.m + K @ (z - tr.m[:2])
        tr.P = (np.eye(4) - K @ np.array([[1, 0, 0, 0], [0, 1, 0, 0]])) @ tr.P
        tr.P = (tr.P + tr.P.T) / 2
        tr.pose_part = pose_part.copy()
        tr.seen_at, tr.frames, tr.misses = now, tr.frames + 1, 0
        speed = math.hypot(tr.m[2], tr.m[3])
        if tr.state == RESTING and speed > s.rest_mps and \
                speed > 2.0 * math.sqrt(tr.P[2, 2] + tr.P[3, 3]):
            tr.state, tr.moved_at = ROLLING, now  # its sightings show it moving
        if tr.state == ROLLING:
            tr.rolled.append((now, p[0], p[1]))

    # -- the body -------------------------------------------------------------------------
    def touch(self, pose: Pose2, dt: float, mouth_open: bool, now: float,
              pose_cov: tuple[tuple[float, ...], ...] | None = None,
              meet_mps: float = 0.0) -> list[tuple[Track, str]]:
        """What the body at ``pose`` does to each floor ball: taken in, pushed, or nothing.

        As the outline overlaps a ball it pushes it out along the nearest side and sets it
        rolling at ``push_roll`` times the push (at most ``roll_max_mps``); the mouth, open,
        takes in a ball whose centre crosses its roller, meeting it at ``meet_mps`` (a
        take-in that a later sighting may refute). ``pose_cov``: how sure the pose is (a
        pushed ball's place is as sure as the body's).
        """
        s, b = self.s, self.body
        hl, hw, mw, r = b.half_length, b.half_width, b.mouth_half_width, b.ball_radius
        reach = math.hypot(hl, hw) + r
        out = []
        for tr in self.tracks:
            if tr.state == IN or tr.colour not in self.pushable:
                continue
            bx, by = pose.relative(tr.xy)
            if abs(bx) > reach or abs(by) > reach:
                continue
            in_channel = abs(by) <= mw and bx >= hl - b.mouth_depth - r
            if in_channel and bx <= hl and mouth_open:
                # across the mouth, by its own σ: the pose's error placed it and the body alike
                side = np.array([-math.sin(pose.yaw), math.cos(pose.yaw)])
                var = float(side @ tr.own(s.frames_floor_m) @ side)
                tr.state, tr.in_at, tr.in_place = IN, now, tr.xy
                tr.in_speed = max(0.0, meet_mps - (tr.m[2] * math.cos(pose.yaw)
                                                   + tr.m[3] * math.sin(pose.yaw)))
                tr.in_doubt_m = abs(by) + s.in_sigmas * math.sqrt(max(0.0, var))
                out.append((tr, IN))
                continue
            if in_channel and bx > hl:
                continue  # in the opening: the roller is open there
            px, py = max(-hl, min(hl, bx)), max(-hw, min(hw, by))
            gap = math.hypot(bx - px, by - py)
            if gap >= r:
                continue
            if gap > 1e-9:
                nx, ny = (bx - px) / gap, (by - py) / gap
            else:  # its centre inside the body: out along the shallowest side
                depth = {(1.0, 0.0): hl - bx, (-1.0, 0.0): bx + hl, (0.0, 1.0): hw - by,
                         (0.0, -1.0): by + hw}
                nx, ny = min(depth, key=depth.__getitem__)
                px, py = (hl * nx if nx else bx), (hw * ny if ny else by)
            old = tr.xy
            new = pose.apply((px + nx * r, py + ny * r))
            tr.m[0], tr.m[1] = new
            if dt > 0:
                vx, vy = s.push_roll * (new[0] - old[0]) / dt, s.push_roll * (new[1] - old[1]) / dt
                speed = math.hypot(vx, vy)
                k = min(1.0, s.roll_max_mps / speed) if speed > 0 else 0.0
                tr.m[2], tr.m[3] = vx * k, vy * k
                spread = (s.push_roll_sigma / max(s.push_roll, 1e-6)) * speed * k
                tr.P[2:, 2:] = np.diag([spread ** 2 + s.rest_speed_sigma_mps ** 2] * 2)
                tr.P[:2, 2:] = tr.P[2:, :2] = 0.0
            tr.P[:2, :2] += np.eye(2) * s.contact_sigma_m ** 2 * min(1.0, dt * 30)
            if pose_cov is not None:  # the pushed ball is where the body is: as sure as it
                tr.pose_part = pose_share(pose, pose_cov, (px + nx * r, py + ny * r))
            tr.state = ROLLING if math.hypot(tr.m[2], tr.m[3]) >= s.rest_mps else RESTING
            tr.rolled, tr.moved_at = [], now
            out.append((tr, "pushed"))
        return out

    def estimates(self) -> tuple[BallEstimate, ...]:
        """Every track as the blackboard holds it."""
        return tuple(BallEstimate(
            tr.id, tr.colour, float(tr.m[0]), float(tr.m[1]), float(tr.m[2]), float(tr.m[3]),
            _cov2(tr.cov(self.s.frames_floor_m)),
            tr.state, tr.seen_at, tr.frames, tr.moved_at, tr.target, tr.in_at, tr.in_doubt_m,
            self.roll_time_s, tr.in_speed if tr.state == IN else None)
            for tr in self.tracks)
