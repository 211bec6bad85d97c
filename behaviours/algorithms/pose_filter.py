"""The pose as an extended Kalman filter: where the robot is, how sure, and how its drive errs.

The state is the pose (x, y, yaw) and the drive's unknowns: the forward, lateral and turn
gains against the calibration, a yaw drift while moving, and how much slower than
calibrated the wheels respond (the response error). Prediction runs the odometry (at
calibration, gain 1, through the calibrated latency and the first-order response) through
the gains, so travel that the fixes show longer or shorter than the commands said teaches
the gains through the filter's own correlations, and the lateral gain is learned like the
others. Wheels slower than calibrated leave the body behind the modelled one while the
speed changes, and nothing once it settles: the response time is a state too (the odometry
runs at the calibrated one plus it, and gives its own sensitivity to it), so a turn seen
behind its model teaches a slower response, not a smaller turn gain. The priors of the
gains and of the response error are the calibration's own uncertainty. A fix is a landmark
seen at a robot-frame point, with the detector's noise growing with range.

numpy alone, not filterpy: the filter is eight states, one prediction and a point update;
what it needs beyond the algebra (gain limits, the consensus check that refuses to believe an
overconfident pose, a landmark's Jacobian) is its own either way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from corral.perception.geometry import Point, Pose2, wrap

X, Y, YAW, GF, GL, GT, DRIFT, RESPONSE = range(8)
N = 8


@dataclass(frozen=True)
class FilterNoise:
    """What the filter assumes of the drive and of its start.

    From ``behaviours.localise``, and the drive calibration's own uncertainty
    (``behaviours.drive``) for the priors of the gains and the response error.
    """

    start_sigma_m: float  # the start pose's position, m
    start_sigma_deg: float  # ... and heading, deg
    gain_sigma: float  # each drive gain's prior spread about 1 (the calibration's), fraction
    drift_sigma_deg_s: float  # the yaw drift's prior spread, deg/s
    walk_m2_per_m: float  # position variance added per metre travelled, m²/m
    walk_rad2_per_rad: float  # heading variance added per radian turned, rad²/rad
    walk_rad2_per_s: float  # heading variance added per second moving, rad²/s
    gain_walk_per_s: float  # each gain's variance grows this much per second, 1/s
    gain_limits: tuple[float, float]  # the gains stay within these, factor
    drift_limit_deg_s: float  # the drift stays within this either way, deg/s
    response_sigma_s: float  # the response error's prior spread about 0 (the calibration's), s
    response_limits_s: tuple[float, float]  # ... and it stays within these, s
    drift_walk_deg_s: float  # the drift's σ grows as this × √(seconds moving), deg/s per √s
    response_walk_s: float  # the response error's σ grows as this × √s, s per √s


def transition(x: np.ndarray, odo: tuple[float, float, float], moving_s: float,
               per_response: tuple[float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """The state after one odometry step, and the step's Jacobian F = d(after) / d(before).

    ``odo`` is the step at gain 1 (forward m, left m, turn rad) as the odometry gave it at
    the response in effect; ``per_response`` how it changes per second more of the response
    (``Odometry.per_response``): the response error reaches the step through it, in the
    translation and, through the mid-step heading, in its direction.
    """
    df, dl, dth = odo
    gf, gl, gt, d = x[GF], x[GL], x[GT], x[DRIFT]
    dyaw = gt * dth + d * moving_s
    mid = x[YAW] + dyaw / 2
    c, s = math.cos(mid), math.sin(mid)
    dx, dy = c * gf * df - s * gl * dl, s * gf * df + c * gl * dl
    F = np.eye(N)
    F[X, YAW], F[Y, YAW] = -dy, dx
    F[X, GF], F[X, GL], F[Y, GF], F[Y, GL] = c * df, -s * dl, s * df, c * dl
    F[X, GT], F[Y, GT] = -dy * dth / 2, dx * dth / 2
    F[X, DRIFT], F[Y, DRIFT] = -dy * moving_s / 2, dx * moving_s / 2
    F[YAW, GT], F[YAW, DRIFT] = dth, moving_s
    pf, pl, pt = per_response
    turned = gt * pt / 2  # d(mid heading) / d(response error)
    F[X, RESPONSE] = c * gf * pf - s * gl * pl - dy * turned
    F[Y, RESPONSE] = s * gf * pf + c * gl * pl + dx * turned
    F[YAW, RESPONSE] = gt * pt
    after = x.copy()
    after[X] += dx
    after[Y] += dy
    after[YAW] = wrap(x[YAW] + dyaw)
    return after, F


def observe(x: np.ndarray, mark: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Where the landmark ``mark`` (world) is seen from state ``x`` (robot frame), and H.

    H is the Jacobian d(seen) / d(state).
    """
    c, s = math.cos(x[YAW]), math.sin(x[YAW])
    ex, ey = mark[0] - x[X], mark[1] - x[Y]
    h = np.array([c * ex + s * ey, -s * ex + c * ey])
    H = np.zeros((2, N))
    H[0, X], H[0, Y], H[0, YAW] = -c, -s, h[1]
    H[1, X], H[1, Y], H[1, YAW] = s, -c, -h[0]
    return h, H


class PoseFilter:
    """An EKF over (x, y, yaw, forward, lateral and turn gains, yaw drift, response error)."""

    def __init__(self, start: Pose2, noise: FilterNoise) -> None:
        self.noise = noise
        self.x = np.array([*start, 1.0, 1.0, 1.0, 0.0, 0.0])
        self.P = np.diag([noise.start_sigma_m ** 2, noise.start_sigma_m ** 2,
                          math.radians(noise.start_sigma_deg) ** 2, noise.gain_sigma ** 2,
                          noise.gain_sigma ** 2, noise.gain_sigma ** 2,
                          math.radians(noise.drift_sigma_deg_s) ** 2,
                          noise.response_sigma_s ** 2])

    @property
    def pose(self) -> Pose2:
        """The mean pose, world frame."""
        return Pose2(float(self.x[X]), float(self.x[Y]), float(self.x[YAW]))

    @property
    def gains(self) -> tuple[float, float, float]:
        """The drive's forward, lateral and turn gains as the filter has them, factor."""
        return (float(self.x[GF]), float(self.x[GL]), float(self.x[GT]))

    @property
    def gains_sigma(self) -> tuple[float, float, float]:
        """How unsure the filter is of each gain, σ (factor)."""
        forward, left, turn = (math.sqrt(max(0.0, float(self.P[i, i]))) for i in (GF, GL, GT))
        return forward, left, turn

    @property
    def response_error(self) -> float:
        """How much slower than calibrated the wheels' response is, as learned, s."""
        return float(self.x[RESPONSE])

    @property
    def drift(self) -> float:
        """The yaw drift while moving, rad/s."""
        return float(self.x[DRIFT])

    @property
    def cov(self) -> tuple[tuple[float, ...], ...]:
        """The pose's 3×3 covariance (x, y, yaw): m², m·rad, rad²."""
        return tuple(tuple(float(v) for v in row) for row in self.P[:3, :3])

    def place(self, pose: Pose2) -> None:
        """Moves the mean to ``pose`` (set from outside: a test, a restart)."""
        self.x[:3] = pose

    def predict(self, odo: tuple[float, float, float], moving_s: float, dt: float,
                per_response: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> None:
        """One odometry step at gain 1 (forward m, left m, turn rad), ``moving_s`` s moving.

        ``moving_s``: how long of the step the wheels acted on a motion (after the latency
        and the dead band); the drift and the heading's walk run only then. Every state
        gets process noise, so none freezes after an early wrong fix.
        """
        n = self.noise
        self.x, F = transition(self.x, odo, moving_s, per_response)
        q = np.zeros(N)
        q[X] = q[Y] = n.walk_m2_per_m * math.hypot(odo[0], odo[1])
        q[YAW] = n.walk_rad2_per_rad * abs(odo[2]) + n.walk_rad2_per_s * moving_s
        q[GF] = q[GL] = q[GT] = n.gain_walk_per_s * dt
        q[DRIFT] = math.radians(n.drift_walk_deg_s) ** 2 * moving_s
        q[RESPONSE] = n.response_walk_s ** 2 * dt
        self.P = F @ self.P @ F.T + np.diag(q)

    def innovation(self, seen: Point, mark: Point, sigma: float
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The landmark ``mark`` (world) seen at ``seen`` (robot): residual, Jacobian, S."""
        h, H = observe(self.x, mark)
        S = H @ self.P @ H.T + np.eye(2) * sigma * sigma
        return np.array(seen) - h, H, S

    def distance(self, seen: Point, mark: Point, sigma: float) -> float:
        """How far (Mahalanobis, σ) the landmark is seen from where the filter expects it."""
        r, _, S = self.innovation(seen, mark, sigma)
        return float(math.sqrt(r @ np.linalg.solve(S, r)))

    def update(self, seen: Point, mark: Point, sigma: float) -> float:
        """Corrects by the landmark ``mark`` (world) seen at robot-frame ``seen``, noise σ m.

        Returns the innovation's normalised square (r S⁻¹ r: 2 on average for an honest
        filter), for whoever tunes the noise to what the fixes show.
        """
        r, H, S = self.innovation(seen, mark, sigma)
        S_inv = np.linalg.inv(S)
        nis = float(r @ S_inv @ r)
        K = self.P @ H.T @ S_inv
        self.x += K @ r
        IKH = np.eye(N) - K @ H
        self.P = IKH @ self.P @ IKH.T + K @ (np.eye(2) * sigma * sigma) @ K.T  # Joseph form
        self.bound()
        return nis

    def doubt(self, shift: Pose2, gate: float) -> None:
        """Widens the pose's covariance so that a shift the landmarks agree on is within gate σ.

        When several landmarks agree on a pose that the filter holds impossible (a heading
        found again by search, a slip the model never saw), the filter was sure of a wrong
        pose: its covariance grows until that pose is ``gate`` σ away, so the fix is taken.
        """
        e = np.array([shift[0], shift[1], wrap(shift[2])])
        m = float(e @ np.linalg.solve(self.P[:3, :3], e))
        if m > gate * gate:
            self.P[:3, :3] *= m / (gate * gate)

    def bound(self) -> None:
        """Keeps the gains, the drift and the response error in their limits, the yaw wrapped."""
        n, x = self.noise, self.x
        lo, hi = min(n.gain_limits), max(n.gain_limits)
        x[GF:GT + 1] = np.clip(x[GF:GT + 1], lo, hi)
        limit = math.radians(n.drift_limit_deg_s)
        x[DRIFT] = min(limit, max(-limit, x[DRIFT]))
        x[RESPONSE] = min(max(n.response_limits_s), max(min(n.response_limits_s), x[RESPONSE]))
        x[YAW] = wrap(x[YAW])
