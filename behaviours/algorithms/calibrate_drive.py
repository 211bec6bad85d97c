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
moves, with the speed known, and graded as WPILib's SysId grades its fits: R² and RMSE of
the fitted model against the poses measured during the moves, for each axis.

Before any of that, each axis's first moves are checked for direction
(:func:`wiring_mistakes`): a reversed sign or two swapped indices in the frame map make
the robot move the other way, or along another axis, and no speed is fitted from that.
"""

from __future__ import annotations

import dataclasses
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
    kind: str = "move"  # "probe": a short check of the wiring, judged for direction only;
    # "ramp": the command rising from 0 to ``command`` over the hold, for the dead band

    @property
    def probe(self) -> bool:
        """Whether this is a probe of the wiring (not fitted)."""
        return self.kind == "probe"

    @property
    def hold_s(self) -> float:
        """How long the command was held, s."""
        return self.stopped - self.began


MIN_TRAVEL = 0.3  # a move shorter than this share of its planned travel on every axis: no move
OUTLIER_SIGMAS = 5.0  # a pose this many robust deviations off the model is a wrong frame
REST_MOTION = 0.05  # the dead band's ramp: moving once this share of the planned travel is done


@dataclass(frozen=True)
class AxisFit:
    """One axis's full-scale speed (m/s, or deg/s for the turn), its uncertainty, and moves.

    ``r2`` and ``rmse`` grade the fitted first-order model against the poses during the
    moves (RMSE in m, or deg for the turn).
    """

    speed: float
    uncertainty: float
    moves: int
    r2: float = 1.0
    rmse: float = 0.0
    rest_noise: float = 0.0  # RMS jitter of the poses at rest before the moves (as rmse)


@dataclass(frozen=True)
class Mistake:
    """An axis that did not move as commanded: the likely wiring mistake in the frame map.

    ``moved`` is the axis the robot mostly moved along (``"none"`` when it barely moved) and
    ``sign`` whether along (+1) or against (-1) the command's direction on that axis.
    """

    axis: str
    moved: str
    sign: int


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
    raw_dead_time_s: float = 0.0  # the best dead time before the floor at 0, s
    dead_band: float | None = None  # the smallest command that moved the robot (the ramp)
    # travel along each axis (rows: forward, left, turn commanded; columns: forward, left,
    # turn), as a share of what the same command on that axis gives (the diagonal about 1)
    coupling: tuple[tuple[float, float, float], ...] = ()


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


def travel_shares(move: Move, samples: list[tuple[float, Pose2]], rest_s: float,
                  full: dict[str, float]) -> dict[str, float] | None:
    """Each axis's travel in ``move`` as a share of what the move's command gives on it.

    Signed along the command (+1: the way it was commanded), and normalised by what the
    move's command and hold would give on that axis at its full-scale speed (``full``: m/s,
    and rad/s for the turn). None when the poses at rest are too few.
    """
    before = _rest_pose(samples, move.began - rest_s, move.began)
    after = _rest_pose(samples, move.settled - rest_s, move.settled)
    if before is None or after is None:
        return None
    planned = abs(move.command) * move.hold_s
    sign = math.copysign(1.0, move.command)
    return {axis: sign * displacement(before, after, axis) / (full[axis] * planned)
            for axis in AXES}


def mean_shares(moves: list[Move], samples: list[tuple[float, Pose2]], rest_s: float,
                full: dict[str, float]) -> dict[str, dict[str, float] | None]:
    """For each commanded axis, the mean :func:`travel_shares` of its moves (None: none)."""
    out: dict[str, dict[str, float] | None] = {}
    for axis in AXES:
        shares = [s for m in moves if m.axis == axis
                  if (s := travel_shares(m, samples, rest_s, full)) is not None]
        out[axis] = {a: statistics.fmean(s[a] for s in shares) for a in AXES} \
            if shares else None
    return out


def wiring_mistakes(moves: list[Move], samples: list[tuple[float, Pose2]], rest_s: float,
                    full: dict[str, float]) -> list[Mistake]:
    """The axes whose moves went the other way, along another axis, or nowhere.

    Each axis's moves (both ways) are averaged as shares of their planned travel: the axis
    with the largest share is where the robot really went. It must be the commanded axis,
    with a positive share. Axes with no measured move are not judged.
    """
    mistakes = []
    for axis, mean in mean_shares(moves, samples, rest_s, full).items():
        if mean is None:
            continue
        moved = max(AXES, key=lambda a: abs(mean[a]))
        if abs(mean[moved]) < MIN_TRAVEL:
            mistakes.append(Mistake(axis, "none", 0))
        elif moved != axis or mean[moved] < 0:
            mistakes.append(Mistake(axis, moved, 1 if mean[moved] > 0 else -1))
    return mistakes


def dead_band(command: np.ndarray, travel: np.ndarray, threshold: float,
              travel_per_command2: float) -> float | None:
    """The smallest command that moved the robot, from a slow ramp (None: it never moved).

    ``command`` and ``travel`` are the ramp's samples in time order: the command the wheels
    acted on at each, and the travel along the ramp's axis from its start. Commands below
    the dead band give nothing and those above it their full speed, so from where the
    robot left rest the travel is ``travel_per_command2`` × (command² - band²): each sample
    past ``threshold`` (and staying past it) gives the band, and their median is taken.
    """
    beyond = np.abs(travel) > threshold
    staying = np.flip(np.minimum.accumulate(np.flip(beyond)))  # past it, and for good
    if not staying.any():
        return None
    band2 = command[staying] ** 2 - np.abs(travel[staying]) / travel_per_command2
    return float(math.sqrt(max(0.0, float(np.median(band2)))))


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
    ramps = [m for m in moves if m.kind == "ramp"]
    moves = [m for m in moves if m.kind == "move"]
    taus = np.arange(0.01, 0.6001, 0.005) if taus is None else taus
    dead_times = np.arange(-0.05, 0.2501, 0.005) if dead_times is None else dead_times
    speeds: dict[str, list[float]] = {axis: [] for axis in AXES}
    courses = []  # (times since the command began, travel, settled travel, hold, noise)
    course_moves = []  # the move of each course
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
        course_moves.append(move)
    short = [axis for axis in AXES if len(speeds[axis]) < 2]
    if short:
        raise FitError(f"fewer than two moves measured on {', '.join(short)} (both green "
                       "balls must stay in view)")
    tau, raw_dead, tau_spread = _fit_response(courses, taus, dead_times)
    dead = max(0.0, raw_dead)  # a command cannot act before it is sent
    farthest = max(math.dist(rests[0].xy, p.xy) for p in rests)
    axes = {}
    for axis in AXES:
        fitted = _axis_fit(speeds[axis])
        scale = math.degrees(1.0) if axis == "turn" else 1.0
        mine = [(c, m.command) for c, m in zip(courses, course_moves, strict=True)
                if m.axis == axis]
        r2, rmse = fit_quality(mine, fitted.speed / scale, tau, dead)
        jitter = math.sqrt(statistics.median(c[4] for c, _ in mine)) if mine else 0.0
        axes[axis] = dataclasses.replace(fitted, r2=r2, rmse=scale * rmse,
                                         rest_noise=scale * jitter)
    full = {"forward": axes["forward"].speed, "left": axes["left"].speed,
            "turn": math.radians(axes["turn"].speed)}
    band = ramp_dead_band(ramps[0], samples, rest_s, full, tau + dead) if ramps else None
    return DriveFit(axes["forward"], axes["left"], axes["turn"], tau, tau_spread, dead,
                    farthest, tuple(skipped), raw_dead_time_s=raw_dead, dead_band=band,
                    coupling=coupling(moves, samples, rest_s, full))


def ramp_dead_band(ramp: Move, samples: list[tuple[float, Pose2]], rest_s: float,
                   full: dict[str, float], lag_s: float) -> float | None:
    """The dead band from a slow ramp of the command on ``ramp.axis`` (None: not measured).

    Each pose is paired with the command the wheels were acting on then: the ramp's, ``lag_s``
    (the dead time and the time constant) earlier. Motion begins where the travel leaves
    the poses' jitter at rest by four deviations, or ``REST_MOTION`` of the ramp's travel.
    """
    before = _rest_pose(samples, ramp.began - rest_s, ramp.began)
    if before is None:
        return None
    still = [displacement(before, p, ramp.axis) for t, p in samples
             if ramp.began - rest_s <= t <= ramp.began]
    during = [(t, p) for t, p in samples if ramp.began <= t <= ramp.stopped]
    if len(still) < 3 or not during:
        return None
    t = np.array([t for t, _ in during])
    command = ramp.command * np.clip((t - ramp.began - lag_s) / ramp.hold_s, 0.0, 1.0)
    travel = np.array([displacement(before, p, ramp.axis) for _, p in during])
    planned = full[ramp.axis] * abs(ramp.command) * ramp.hold_s / 2
    per_command2 = full[ramp.axis] * ramp.hold_s / (2 * abs(ramp.command))  # ∫ c dt = c²/2r
    return dead_band(np.abs(command), travel,
                     max(REST_MOTION * planned, 4 * statistics.pstdev(still)), per_command2)


def fit_quality(courses: list[tuple[tuple[np.ndarray, np.ndarray, float, float, float], float]],
                speed: float, tau: float, dead: float) -> tuple[float, float]:
    """(R², RMSE) of the fitted first-order model against the measured travel of ``courses``.

    Each course comes with its command; the model is ``speed`` × command × the unit travel
    of a drive with time constant ``tau`` and dead time ``dead``. RMSE is in the course's
    unit (m, or rad).
    """
    measured, modelled = [], []
    for (t, travel, _, hold, _), command in courses:
        measured.append(travel)
        modelled.append(speed * command * _shape(t - dead, hold, tau))
    if not measured:
        return 0.0, math.inf
    y, f = np.concatenate(measured), np.concatenate(modelled)
    # A frame whose green balls were matched wrong is one pose far off: it says nothing of
    # the drive. Poses beyond OUTLIER_SIGMAS robust deviations are left out; a stall or a
    # wrong speed moves whole stretches of poses, which stay in.
    r = y - f
    sigma = 1.4826 * float(np.median(np.abs(r - np.median(r))))
    keep = np.abs(r - np.median(r)) <= OUTLIER_SIGMAS * sigma + 1e-9
    y, r = y[keep], r[keep]
    residual = float(np.sum(r ** 2))
    total = float(np.sum((y - np.mean(y)) ** 2))
    return (1.0 - residual / total if total > 0 else 0.0), math.sqrt(residual / len(y))


def coupling(moves: list[Move], samples: list[tuple[float, Pose2]], rest_s: float,
             full: dict[str, float]) -> tuple[tuple[float, float, float], ...]:
    """The travel along every axis for a command on each (3 × 3, :func:`travel_shares`).

    Rows are the commanded axis, columns where the robot went, each a share of what the
    same command on that axis gives at the fitted speeds ``full``: the diagonal is about 1,
    and off it a forward command that also drifts sideways or turns (a misaligned roller)
    shows.
    """
    means = mean_shares(moves, samples, rest_s, full)
    rows = [means[axis] or dict.fromkeys(AXES, 0.0) for axis in AXES]
    return tuple((row[AXES[0]], row[AXES[1]], row[AXES[2]]) for row in rows)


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
