"""The drive calibration from scripted moves watched by the camera: a pure fit.

Each move holds one command (forward, left or turn, at a fraction of full scale) for a
known time, then STOP until the wheels have settled. The camera gives the robot's pose
from the two green balls in every frame (stamped at capture). Two facts make the fit
simple and robust:

- a first-order drive that settles moves exactly ``speed × command × hold`` in the end,
  whatever its time constant: the full-scale speed is the settled displacement over
  ``command × hold``;
- moves each way cancel a constant bias, such as a yaw drift while moving.

The time constant (and the command's dead time) is then fitted to the poses during the
moves, with the speed known.
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass

import numpy as np

from corral.perception.geometry import Pose2, wrap

AXES = ("forward", "left", "turn")


@dataclass(frozen=True)
class Move:
    """One scripted move: ``command`` (fraction, signed) on ``axis`` from ``began`` to ``stopped``.

    ``settled`` is when the wheels are taken to be still again (the end of the wait after).
    Times are the controller's clock, s.
    """

    name: str
    axis: str
    command: float
    began: float
    stopped: float
    settled: float

    @property
    def hold_s(self) -> float:
        """How long the command was held, s."""
        return self.stopped - self.began


@dataclass(frozen=True)
class AxisFit:
    """One axis's full-scale speed (m/s, or deg/s for the turn), its uncertainty, and moves."""

    speed: float
    uncertainty: float
    moves: int


@dataclass(frozen=True)
class DriveFit:
    """What the moves show: each axis's full-scale speed, the time constant, the dead time."""

    forward: AxisFit
    left: AxisFit
    turn: AxisFit
    response_time_s: float
    response_uncertainty_s: float
    dead_time_s: float
    farthest_m: float  # the farthest a pose at rest was from the first, m
    skipped: tuple[str, ...] = ()  # moves not measured: too few frames at rest


class FitError(ValueError):
    """The moves cannot be measured: too few poses at rest, or an axis with no move."""


def _trimmed_mean(values: list[float], cut: float = 0.2) -> float:
    """The mean of ``values`` less the ``cut`` share at each end (a wrong frame or two)."""
    ordered = sorted(values)
    k = int(len(ordered) * cut)
    return statistics.fmean(ordered[k:len(ordered) - k])


def _rest_pose(samples: list[tuple[float, Pose2]], start: float, end: float) -> Pose2 | None:
    """The pose at rest from the samples in [start, end] (trimmed means), or None (< 3)."""
    near = [p for t, p in samples if start <= t <= end]
    if len(near) < 3:
        return None
    yaw0 = near[0].yaw
    return Pose2(_trimmed_mean([p.x for p in near]), _trimmed_mean([p.y for p in near]),
                 yaw0 + _trimmed_mean([wrap(p.yaw - yaw0) for p in near]))


def displacement(before: Pose2, after: Pose2, axis: str) -> float:
    """How far ``after`` lies from ``before`` along ``axis`` of ``before``: m, or rad."""
    step = before.inverse().compose(after)
    return {"forward": step.x, "left": step.y, "turn": wrap(step.yaw)}[axis]


def _shape(t: np.ndarray, hold: float, tau: np.ndarray | float) -> np.ndarray:
    """A first-order drive's travel at unit speed, ``t`` after the command began.

    ``t`` and ``tau`` broadcast against each other (a grid of time constants at once).
    """
    tau = np.maximum(tau, 1e-6)
    during = t - tau * (1.0 - np.exp(-np.clip(t, 0.0, None) / tau))
    after = hold - tau * np.exp(-np.clip(t - hold, 0.0, None) / tau) * (1.0 - np.exp(-hold / tau))
    return np.where(t <= 0.0, 0.0, np.where(t <= hold, during, after))


def _axis_fit(values: list[float]) -> AxisFit:
    """The mean of per-move estimates, with its standard error (0 with one move)."""
    mean = statistics.fmean(values)
    spread = statistics.stdev(values) / math.sqrt(len(values)) if len(values) > 1 else 0.0
    return AxisFit(mean, spread, len(values))


def fit_drive(moves: list[Move], samples: list[tuple[float, Pose2]], rest_s: float,
              taus: np.ndarray | None = None, dead_times: np.ndarray | None = None) -> DriveFit:
    """The drive's full-scale speeds, time constant and dead time from the moves.

    Args:
        moves: the scripted moves, in order.
        samples: (capture time, pose from the green balls), one per frame.
        rest_s: how long before a move begins, and before it is settled, the robot is at
            rest: the poses of those windows are medianed.
        taus: time constants to try, s (default 0.01-0.60 in 5 ms steps).
        dead_times: dead times to try, s (default -0.05-0.25 in 5 ms steps).

    Raises:
        FitError: a move without enough poses at rest, or an axis with no move.
    """
    taus = np.arange(0.01, 0.6001, 0.005) if taus is None else taus
    dead_times = np.arange(-0.05, 0.2501, 0.005) if dead_times is None else dead_times
    speeds: dict[str, list[float]] = {axis: [] for axis in AXES}
    courses = []  # (times since the command began, travel, settled travel, hold, noise)
    rests = []
    skipped = []
    for move in moves:
        before = _rest_pose(samples, move.began - rest_s, move.began)
        after = _rest_pose(samples, move.settled - rest_s, move.settled)
        if before is None or after is None:
            skipped.append(move.name)  # both green balls not seen enough at rest
            continue
        rests += [before, after]
        travel = displacement(before, after, move.axis)
        scale = math.degrees(1.0) if move.axis == "turn" else 1.0
        speeds[move.axis].append(scale * travel / (move.command * move.hold_s))
        window = [(t, p) for t, p in samples if move.began - rest_s <= t <= move.settled]
        still = [displacement(before, p, move.axis) for t, p in window if t <= move.began]
        noise = statistics.pvariance(still) if len(still) > 2 else 0.0
        courses.append((np.array([t - move.began for t, _ in window]),
                        np.array([displacement(before, p, move.axis) for _, p in window]),
                        travel, move.hold_s, noise))
    short = [axis for axis in AXES if len(speeds[axis]) < 2]
    if short:
        raise FitError(f"fewer than two moves measured on {', '.join(short)} (both green "
                       "balls must stay in view)")
    tau, dead, tau_spread = _fit_response(courses, taus, dead_times)
    farthest = max(math.dist(rests[0].xy, p.xy) for p in rests)
    return DriveFit(_axis_fit(speeds["forward"]), _axis_fit(speeds["left"]),
                    _axis_fit([abs(v) for v in speeds["turn"]]), tau, tau_spread, dead,
                    farthest, tuple(skipped))


def _fit_response(courses: list[tuple[np.ndarray, np.ndarray, float, float, float]],
                  taus: np.ndarray, dead_times: np.ndarray) -> tuple[float, float, float]:
    """(time constant, dead time, the time constant's spread over moves) by grid search.

    Every move's travel is compared, normalised by its settled travel, with a first-order
    drive's; each move weighs by how still its poses were at rest (a turn or a sideways
    move measured through a noisy heading weighs less than a move toward the basket). The
    pair with the least weighted squared error wins. The spread is the standard error of
    the best time constants of the moves one by one.
    """
    def errors(t: np.ndarray, travel: np.ndarray, settled: float, hold: float,
               noise: float) -> np.ndarray:
        unit = travel / (settled / hold) if settled != 0 else travel  # travel at unit speed
        model = _shape(t[None, None, :] - dead_times[None, :, None], hold,
                       taus[:, None, None])
        weight = 1.0 / max(noise / (settled / hold) ** 2, 1e-8)
        return weight * np.sum((unit[None, None, :] - model) ** 2, axis=2)
    per_move = [errors(*course) for course in courses]
    total = np.sum(per_move, axis=0)
    i, j = np.unravel_index(int(np.argmin(total)), total.shape)
    best = [float(taus[int(np.argmin(e[:, j]))]) for e in per_move]
    spread = statistics.stdev(best) / math.sqrt(len(best)) if len(best) > 1 else 0.0
    return float(taus[i]), float(dead_times[j]), spread
