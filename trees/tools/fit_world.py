"""``corral fit-world``: a world profile estimated from runs' logs, each value with its ±.

Only what a real robot's log holds is read: run.mcap's ``/tick`` (the Observations as the
tree got them, the commands sent, the controller's own pose) and ``/run`` (the camera's
and the drive's configured settings; never ``sim``). The simulator's truth (``/pose/true``,
``/arena``) is never opened. What is fitted, and how:

- the camera: latency, its jitter and the drop rate are the values for which the
  simulator's own frame pipeline (``sim.faults.delivered``) delivers frames as the log
  shows them (their age on arrival, and how many arrive); stalls are the long gaps;
- detection: a confirmed ball well in view with no detection near it is a miss; a
  detection that no detection of its colour in the frames around it confirms (world frame,
  by the controller's pose) is a false blob;
- range noise: the jitter of still balls' positions while the robot stands still;
- the drive: the motion that pairs of frames show (two or more red or green balls seen in
  both: visual odometry by ``fit_pose``) against the motion the commands imply: per run,
  the dead band and the wheels' response that fit it best, then its forward and turn gains
  and yaw drift while moving; the lateral gain pooled over the runs. Each gain is then
  weighed with the one the pose filter learned (``learned_gains``);
- the mounting: the floor fit's pitch, roll and height against the configured ones.

Everything else (slip, command latency, contact) stays as in the base world.
"""

from __future__ import annotations

import dataclasses
import math
import statistics
from dataclasses import dataclass
from functools import partial
from typing import Any

import numpy as np

from corral.behaviours.algorithms.fixes import fit_pose
from corral.behaviours.drive import DriveCalibration, Odometry
from corral.perception.geometry import from_frame
from corral.perception.observation import COLORS
from corral.sim.config import WorldProfile
from corral.sim.faults import delivered
from corral.transport.codec import MotionCommand
from corral.trees.logs.reader import LogError, RunData

STALL_FRAMES = 6  # a gap of this many frame times or more is a stall, not drops
MISS_RADIUS_M = 0.25  # a confirmed ball with a detection of its colour this near was seen
FALSE_RADIUS_M = 0.15  # a detection with one of its colour this near in a frame around it is real
FALSE_FRAMES = 4  # ... in this many frames either side
IN_VIEW_M = (0.6, 2.2)  # a confirmed ball counts for misses between these ranges
EDGE_DEG = 10.0  # ... and this far inside the image's edges
ODO_WINDOW_S = 1.5  # frames paired for visual odometry are at least this far apart
ODO_MATCH_M = 0.35  # a still ball is the same in both frames when this near where predicted
DEAD_BANDS = tuple(round(0.01 * k, 2) for k in range(11))  # the drive's dead bands tried
TURN_MODEL_RAD = 0.01  # how far a window's turn is off its fit (slip, drift), rad
RESPONSES = tuple(round(0.01 * k, 2) for k in range(51))  # the wheels' responses tried, s
NEEDED = ("observation", "fresh", "command", "pose", "confirmed")  # the /tick fields it reads


@dataclass(frozen=True)
class Estimate:
    """One fitted value with its ± (one standard error) and how much data it rests on."""

    value: float
    pm: float
    n: int


@dataclass
class Fit:
    """What the logs gave, by WorldProfile field, and the profile it makes over ``base``."""

    logs: int
    estimates: dict[str, Estimate]
    profile: WorldProfile
    sources: dict[str, tuple[Estimate, Estimate]]  # each gain: (frame pairs, pose filter)


def _mean_pm(values: list[float]) -> Estimate:
    """The mean, its standard error across runs (0 for one run), and the count."""
    pm = statistics.stdev(values) / math.sqrt(len(values)) if len(values) > 1 else 0.0
    return Estimate(statistics.fmean(values), pm, len(values))


def _fresh(run: RunData) -> list[dict[str, Any]]:
    """The ticks that brought a new Observation."""
    return [r for r in run.ticks if r["fresh"] and r["observation"] is not None]


def check(run: RunData) -> None:
    """LogError when ``run`` lacks what the fit reads."""
    missing = [k for k in NEEDED if k not in run.ticks[0]]
    if missing:
        raise LogError(f"{run.path}: /tick lacks {', '.join(missing)}: the fit needs "
                       f"{', '.join(NEEDED)}")
    frames = len(_fresh(run))
    if frames < 30:
        raise LogError(f"{run.path}: only {frames} camera frames: the fit needs 30 or more")
    for key in ("camera", "behaviours"):
        if key not in run.run.get("settings", {}):
            raise LogError(f"{run.path}: /run lacks settings.{key}, which the fit needs")


# -- the camera ---------------------------------------------------------------------------
class _Pipeline:
    """The simulator's frame pipeline with common random numbers, for a smooth search."""

    def __init__(self, fps: float, frames: int = 8000) -> None:
        rng = np.random.default_rng(5)
        self.fps, self.u_drop, self.u_jit = fps, rng.random(frames), rng.random(frames)

    def stats(self, latency: float, jitter: float, drop: float) -> tuple[float, float, float]:
        """Mean and spread of the arrivals' age (s), and the fraction of frames that arrive."""
        arrived, age = delivered(latency, jitter, drop, self.fps, self.u_drop, self.u_jit)
        return float(age.mean()), float(age.std()), len(arrived) / len(self.u_drop)


def _solve(f: Any, target: float, lo: float, hi: float) -> float:
    """Where the non-decreasing ``f`` reaches ``target`` in [lo, hi], by bisection."""
    for _ in range(18):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if f(mid) < target else (lo, mid)
    return (lo + hi) / 2


def _camera_run(run: RunData) -> dict[str, float]:
    """One run's camera: latency, jitter, drop (fitted through the pipeline), and stalls."""
    fps = float(run.run["settings"]["camera"]["fps"])
    obs = [r["observation"] for r in _fresh(run)]
    stamps = np.array([o["stamp"] for o in obs])
    age = np.array([o["received"] - o["stamp"] if o["received"] is not None else 0.0
                    for o in obs])
    gaps = np.rint(np.diff(stamps) * fps).astype(int)
    stalls = gaps[gaps >= STALL_FRAMES]
    slots = int(gaps[gaps < STALL_FRAMES].sum()) + 1
    seen = (float(age.mean()), float(age.std()), (len(gaps) - len(stalls) + 1) / slots)
    pipe = _Pipeline(fps)
    best: tuple[float, float, float, float] = (math.inf, 0.0, 0.0, 0.0)
    for jitter in np.arange(0.0, 0.0501, 0.0025):
        latency, drop = max(0.0, seen[0] - 0.5 / fps), max(0.0, 1.0 - seen[2])
        for _ in range(2):  # the latency that gives the mean age, the drop that gives the count
            latency = _solve(lambda v, j=jitter, d=drop: pipe.stats(v, j, d)[0], seen[0],
                             0.0, 0.5)
            drop = _solve(lambda v, j=jitter, lat=latency: -pipe.stats(lat, j, v)[2],
                          -seen[2], 0.0, 0.9)
        got = pipe.stats(latency, float(jitter), drop)
        miss = ((got[0] - seen[0]) / 0.002) ** 2 + ((got[1] - seen[1]) / 0.002) ** 2 + \
            ((got[2] - seen[2]) / 0.005) ** 2
        if miss < best[0]:
            best = (miss, latency, float(jitter), drop)
    dt = 1.0 / fps
    minutes = (stamps[-1] - stamps[0]) / 60.0
    return {"latency": best[1], "jitter": best[2], "drop": best[3],
            "stalls_per_min": len(stalls) / max(minutes, 1e-9),
            "stall_s": float(((stalls - 1) * dt).max()) if len(stalls) else 0.0}


def fit_camera(runs: list[RunData]) -> dict[str, Estimate]:
    """The camera's latency range and jitter, the drop rate and the stalls."""
    per = [_camera_run(r) for r in runs]
    lat = _mean_pm([p["latency"] for p in per])
    spread = math.sqrt(3.0) * (statistics.stdev(p["latency"] for p in per)
                               if len(per) > 1 else 0.0)
    stall_s = max(p["stall_s"] for p in per)
    return {
        "camera_latency_min_s": Estimate(max(0.0, lat.value - spread), lat.pm, lat.n),
        "camera_latency_max_s": Estimate(lat.value + spread, lat.pm, lat.n),
        "camera_latency_mean_s": lat,
        "camera_latency_jitter_s": _mean_pm([p["jitter"] for p in per]),
        "frame_drop": _mean_pm([p["drop"] for p in per]),
        "stalls_per_min": _mean_pm([p["stalls_per_min"] for p in per]),
        "stall_max_s": Estimate(stall_s, 1.0 / runs[0].run["settings"]["camera"]["fps"],
                                len(per)),
    }


# -- detection ----------------------------------------------------------------------------
def _world(pose: list[float], x: float, y: float) -> tuple[float, float]:
    return from_frame((x, y), (pose[0], pose[1]), pose[2])


def _detection_run(run: RunData) -> tuple[int, int, int, int]:
    """(confirmed balls in view, of them missed, frames, false blobs) in one run."""
    cam = run.run["settings"]["camera"]
    half = math.atan(cam["width"] / 2.0 / cam["fx"]) - math.radians(EDGE_DEG)
    ticks = [r for r in _fresh(run) if r["confirmed"] is not None and r["pose"] is not None]
    seen = [{c: [_world(r["pose"], d["x"], d["y"]) for d in r["observation"][c]]
             for c in COLORS} for r in ticks]
    expected = missed = false = 0
    for k, r in enumerate(ticks):
        obs, confirmed = r["observation"], r["confirmed"]
        balls = [(c, x, y, math.hypot(x, y), math.atan2(y, x)) for c in COLORS
                 for x, y in confirmed[c]]
        for c, x, y, rng, bearing in balls:
            if not (IN_VIEW_M[0] <= rng <= IN_VIEW_M[1] and abs(bearing) < half):
                continue
            if any(r2 < rng - 0.02 and abs(b2 - bearing) < 2 * math.atan(0.06 / r2)
                   for _, x2, y2, r2, b2 in balls if (x2, y2) != (x, y)):
                continue  # behind another ball
            expected += 1
            missed += not any(math.hypot(d["x"] - x, d["y"] - y) < MISS_RADIUS_M
                              for d in obs[c])
        around = [j for j in range(max(0, k - FALSE_FRAMES),
                                   min(len(ticks), k + FALSE_FRAMES + 1)) if j != k]
        for c in COLORS:
            for p in seen[k][c]:
                false += not any(math.dist(p, q) < FALSE_RADIUS_M for j in around
                                 for q in seen[j][c])
    return expected, missed, len(ticks), false


def fit_detection(runs: list[RunData]) -> dict[str, Estimate]:
    """The miss rate and the false blobs per frame, each the mean over runs."""
    per = [_detection_run(r) for r in runs]
    miss = [m / e for e, m, _, _ in per if e]
    if not miss:
        raise LogError(f"{runs[0].path}: no confirmed ball was ever well in view: the fit "
                       "cannot tell misses")
    return {"miss": _mean_pm(miss), "false_blobs": _mean_pm([f / n for _, _, n, f in per])}


def _jitter_run(run: RunData) -> list[tuple[float, float]]:
    """(range m, squared change m²) of still balls between frames one frame time apart.

    The robot's motion between them (at calibration, a few mm) is taken out; what is left
    is twice each frame's position noise, per axis.
    """
    odometry = _odometry(run)
    clock, steps = odometry
    fps = float(run.run["settings"]["camera"]["fps"])
    ticks = _fresh(run)
    out = []
    for ra, rb in zip(ticks, ticks[1:], strict=False):
        a, b = ra["observation"], rb["observation"]
        if not 0 < b["stamp"] - a["stamp"] < 1.5 / fps:
            continue
        ka, kb = (int(np.searchsorted(clock, t, side="right")) for t in (a["stamp"], b["stamp"]))
        dx, dy, dyaw = (float(v) for v in steps[ka:kb, :3].sum(axis=0))
        before = _still_balls(ra, odometry)
        for c, x, y in _still_balls(rb, odometry):
            px, py = from_frame((x, y), (dx, dy), dyaw)
            near = [(math.hypot(x2 - px, y2 - py), x2, y2, math.hypot(x2, y2))
                    for c2, x2, y2 in before if c2 == c]
            if near and min(near)[0] < 0.1:
                d, _, _, rng = min(near)
                out.append((rng, d * d / 2.0))
    return out


def fit_range_noise(runs: list[RunData]) -> dict[str, Estimate]:
    """Position jitter per metre of range (per axis), from still balls frame to frame."""
    per = []
    for run in runs:
        rows = [(r, v) for r, v in _jitter_run(run) if r > 0.3]
        if rows:
            r2 = np.array([r * r for r, _ in rows])
            v = np.array([v for _, v in rows])
            chi2_median = 2 * math.log(2)  # of a squared 2-D distance in units of its σ²
            per.append(math.sqrt(max(0.0, float(np.median(v / r2)) / chi2_median)))
    if not per:
        return {}
    return {"range_noise_per_m": _mean_pm(per)}


# -- the drive ----------------------------------------------------------------------------
def _odometry(run: RunData, **drive: float) -> tuple[np.ndarray, np.ndarray]:
    """Each tick's clock, and the motion since the last as Localise dead-reckons it.

    The motion at calibration, or at the calibration changed by ``drive`` (a dead band, a
    response, a latency tried): forward m, left m, turn rad, and the seconds of it moving.
    """
    cal = dataclasses.replace(DriveCalibration(**run.run["settings"]["behaviours"]["drive"]),
                              **drive)
    odo, sent = Odometry(cal), MotionCommand()
    clock, steps = [], []
    for r in run.ticks:
        now = float(r["clock"])
        last = odo.last
        dx, dy, dyaw = odo(now, sent)
        moves = any(abs(v) >= cal.dead_band for v in sent.values()[:3] if v)
        clock.append(now)
        steps.append((dx, dy, dyaw, now - last if last is not None and moves else 0.0))
        sent = MotionCommand(*r["command"][:5])
    return np.array(clock), np.array(steps)


def _still_balls(record: dict[str, Any], odometry: tuple[np.ndarray, np.ndarray]
                 ) -> list[tuple[str, float, float]]:
    """The red and green balls detected in a tick's frame that a track confirms (no blob).

    The tracks are the tick's, where the body is now; the frame is as old as its latency.
    So each track is first carried back by the motion since the frame's capture
    (``odometry``: :func:`_odometry`'s), else a turning robot's detections miss their tracks
    and the pairs kept are those of the slower turns.
    """
    obs, confirmed = record["observation"], record["confirmed"] or {}
    clock, steps = odometry
    ka, kb = (int(np.searchsorted(clock, t, side="right"))
              for t in (obs["stamp"], float(record["clock"])))
    dx, dy, dyaw = (float(v) for v in steps[ka:kb, :3].sum(axis=0))
    tracks = {c: [from_frame((x, y), (dx, dy), dyaw) for x, y in confirmed.get(c, ())]
              for c in ("red", "green")}
    return [(c, d["x"], d["y"]) for c in ("red", "green") for d in obs[c]
            if any(math.hypot(d["x"] - x, d["y"] - y) < FALSE_RADIUS_M for x, y in tracks[c])]


Window = tuple[float, float, int, int, tuple[float, float, float],
               list[tuple[tuple[float, float], tuple[float, float], float]]]
"""A frame pair of :func:`_windows`: times, ticks, the motion the balls show, their pairs."""


def _windows(run: RunData, odometry: tuple[np.ndarray, np.ndarray]) -> list[Window]:
    """Frame pairs with two or more still balls seen in both.

    Each as (t_a, t_b, tick_a, tick_b, the motion from a to b that the balls show: x, y in
    frame a, m, and turn, rad; the pairs of ball positions). ``odometry`` is
    :func:`_odometry`'s, with no dead band.
    """
    clock, steps = odometry
    ticks = [(i, r) for i, r in enumerate(run.ticks) if r["fresh"]
             and r["observation"] is not None]
    out = []
    j = 0
    for _, ra in ticks:
        ta = ra["observation"]["stamp"]
        while j < len(ticks) and ticks[j][1]["observation"]["stamp"] < ta + ODO_WINDOW_S:
            j += 1
        if j >= len(ticks):
            break
        ib, rb = ticks[j]
        tb = rb["observation"]["stamp"]
        ka, kb = (int(np.searchsorted(clock, t, side="right")) for t in (ta, tb))
        turn = float(steps[ka:kb, 2].sum())
        fwd = float(steps[ka:kb, 0].sum())
        pairs = []
        guess = (fwd, 0.0, turn)
        before = _still_balls(ra, odometry)
        for c, x, y in _still_balls(rb, odometry):
            px, py = from_frame((x, y), guess[:2], guess[2])
            near = [(math.hypot(x2 - px, y2 - py), x2, y2)
                    for c2, x2, y2 in before if c2 == c]
            if near and min(near)[0] < ODO_MATCH_M:
                _, x2, y2 = min(near)
                pairs.append(((x, y), (x2, y2), 1.0))
        if len(pairs) >= 2 and max(math.dist(p[1], q[1]) for p in pairs for q in pairs) >= 0.3:
            pose = fit_pose(pairs, turn, 0.3)
            out.append((ta, tb, ka, kb, (pose[0], pose[1], pose[2]), pairs))
    return out


def _robust_lstsq(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
    """Least squares, then again without rows off by more than 3 robust sigmas.

    With the second fit's residuals' RMS, and each value's variance (inf where no row
    holds it).
    """
    x = np.linalg.lstsq(a, b, rcond=None)[0]
    res = b - a @ x
    sigma = 1.4826 * float(np.median(np.abs(res))) + 1e-12
    keep = np.abs(res) <= 3 * sigma
    x = np.linalg.lstsq(a[keep], b[keep], rcond=None)[0]
    res = b[keep] - a[keep] @ x
    rms = float(np.sqrt(np.mean(res ** 2)))
    held = np.abs(a[keep]).sum(axis=0) > 0
    var = np.full(a.shape[1], np.inf)
    normal = a[keep][:, held].T @ a[keep][:, held]
    var[held] = np.diag(np.linalg.pinv(normal)) * rms ** 2
    return x, rms, var


def _runs_mean(values: np.ndarray, variances: np.ndarray) -> tuple[float, float]:
    """The mean of per-run values over the robot's runs, each weighed by how well it is known.

    A random-effects mean (DerSimonian and Laird): the runs' own spread (their gains truly
    differ) added to each run's variance, so a run that fixes its value poorly (no turn
    with two balls kept in view) counts little, and well-fixed runs count alike. With its
    standard error; with no run's variance known, the plain mean (``_mean_pm``).
    """
    known = np.isfinite(variances) & (variances > 0)
    if not known.any():
        plain = _mean_pm([float(v) for v in values])
        return plain.value, plain.pm
    v, var = values[known], variances[known]
    w = 1.0 / var
    mean = float((w * v).sum() / w.sum())
    q = float((w * (v - mean) ** 2).sum())
    spread = max(0.0, (q - (len(v) - 1)) / (w.sum() - (w ** 2).sum() / w.sum())) \
        if len(v) > 1 else 0.0
    w = 1.0 / (var + spread)
    return float((w * v).sum() / w.sum()), math.sqrt(1.0 / float(w.sum()))


Windows = list[tuple[np.ndarray, list[Any]]]  # per run: its odometry steps, its frame pairs


def _frame_noise(reach: float, noise_per_m: float) -> float:
    """How far off one frame puts a still ball at ``reach`` m, per axis, m.

    A floor of 3 mm, and the range noise.
    """
    return math.hypot(0.003, noise_per_m * reach)


def _sigmas(pairs: list[Any], noise_per_m: float) -> tuple[float, float, float]:
    """How far off a frame pair's motion is, from its balls: along, across (m), turn (rad).

    Balls far away and close together fix the turn poorly, and a turn misjudged by δ
    moves them sideways by their range × δ.
    """
    reach = statistics.fmean(math.hypot(*p[1]) for p in pairs)
    spread = max(math.dist(p[1], q[1]) for p in pairs for q in pairs)
    pos = _frame_noise(reach, noise_per_m) * math.sqrt(2.0)  # both frames' noise
    turn = pos / spread
    return pos, math.hypot(pos, reach * turn), turn


def _turns(per: Windows, noise_per_m: float
           ) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
    """Each run's turn gain and yaw drift while moving (rad/s), the residual, the gains' variances.

    Each run is fitted its own gain: a robot's gains differ from run to run (its battery,
    its floor), and one gain pooled over runs that differ leaks their differences into
    the other axes.
    """
    n = len(per)
    rows, rhs = [], []
    for i, (steps, wins) in enumerate(per):
        for _, _, ka, kb, seen, pairs in wins:
            w = 1.0 / _sigmas(pairs, noise_per_m)[2]
            row = [0.0] * (2 * n)
            row[i] = float(steps[ka:kb, 2].sum()) * w
            row[n + i] = float(steps[ka:kb, 3].sum()) * w
            rows.append(row)
            rhs.append(seen[2] * w)
    x, rms, var = _robust_lstsq(np.array(rows), np.array(rhs))
    return x[:n], x[n:], rms, var[:n]


def _travel(per: Windows, turn_gains: np.ndarray, drifts: np.ndarray,
            noise_per_m: float) -> tuple[np.ndarray, float, np.ndarray]:
    """Each run's forward gain, then the lateral gain (pooled); the residual; the variances.

    The gains that carry the commands onto the pairs' motion; the residual weighted, m.
    The sideways motion a run commands is a few tenths of its forward travel, too little to
    fit a gain per run: the lateral gain is one over the runs, each run's forward gain
    taken out first.
    """
    n = len(per)
    rows, rhs = [], []
    for i, (steps, wins) in enumerate(per):
        for _, _, ka, kb, _, pairs in wins:
            window = steps[ka:kb]
            told = turn_gains[i] * window[:, 2] + drifts[i] * window[:, 3]
            mid = np.cumsum(told) - told / 2  # each step along its mid-step heading
            cos, sin, dx, dy = np.cos(mid), np.sin(mid), window[:, 0], window[:, 1]
            f = ((cos * dx).sum(), (sin * dx).sum())
            lat = ((-sin * dy).sum(), (cos * dy).sum())
            # what the balls' centroid says of the travel, turned by the fitted turn: not
            # the fitted pose's travel, whose error is the balls' range × its turn's error
            # and shares that error with the turn itself
            now = np.mean([p[0] for p in pairs], axis=0)
            then = np.mean([p[1] for p in pairs], axis=0)
            c, s = math.cos(float(told.sum())), math.sin(float(told.sum()))
            seen = then - (c * now[0] - s * now[1], s * now[0] + c * now[1])
            reach = float(np.hypot(*then))
            sigma = math.hypot(_frame_noise(reach, noise_per_m) * math.sqrt(2.0 / len(pairs)),
                               reach * TURN_MODEL_RAD)
            for k in (0, 1):
                row = [0.0] * (n + 1)
                row[i], row[n] = f[k] / sigma, lat[k] / sigma
                rows.append(row)
                rhs.append(float(seen[k]) / sigma)
    return _robust_lstsq(np.array(rows), np.array(rhs))


def _drive(per: Windows, noise_per_m: float) -> tuple[np.ndarray, np.ndarray, tuple[float, float]]:
    """The (forward, lateral, turn) gains over the runs, each run's, and the two residuals.

    Over the runs by ``_runs_mean``; each run's as (forward, lateral, turn, drift rad/s).
    """
    turns, drifts, turn_rms, turn_var = _turns(per, noise_per_m)
    travel, travel_rms, travel_var = _travel(per, turns, drifts, noise_per_m)
    runs = np.column_stack([travel[:-1], np.full(len(per), travel[-1]), turns, drifts])
    gains = np.array([_runs_mean(travel[:-1], travel_var[:-1])[0], travel[-1],
                      _runs_mean(turns, turn_var)[0]])
    return gains, runs, (turn_rms, travel_rms)


def _timing(runs: list[RunData], wins: list[list[Window]], noise_per_m: float
            ) -> tuple[float, list[float]]:
    """The dead band (the robot's: one over the runs) and each run's response, s.

    Those whose odometry the frame pairs fit best, each trial's gains fitted afresh and
    scored by each run's two residuals (turn, travel) against those at the calibration:
    the band over the runs at the calibrated response, each run's response at that band,
    then the band again at those responses.
    """
    cal = [DriveCalibration(**r.run["settings"]["behaviours"]["drive"]) for r in runs]
    scores: dict[tuple[int, float, float], tuple[float, float]] = {}

    def residuals(i: int, band: float, response: float) -> tuple[float, float]:
        if (i, band, response) not in scores:
            steps = _odometry(runs[i], dead_band=band, response_time_s=response)[1]
            scores[i, band, response] = _drive([(steps, wins[i])], noise_per_m)[2]
        return scores[i, band, response]

    def cost(i: int, band: float, response: float) -> float:
        base = residuals(i, cal[i].dead_band, cal[i].response_time_s)
        return sum(r / b for r, b in zip(residuals(i, band, response), base, strict=True))

    def over_runs(band: float, each: list[float]) -> float:
        return sum(cost(i, band, t) for i, t in enumerate(each))

    each = [c.response_time_s for c in cal]
    band = cal[0].dead_band
    for _ in range(2):
        band = min(DEAD_BANDS, key=lambda d: over_runs(d, each))
        each = [min(RESPONSES, key=partial(cost, i, band)) for i in range(len(runs))]
    return band, each


def fit_drive(runs: list[RunData], noise_per_m: float = 0.006) -> dict[str, Estimate]:
    """The gain per axis, the wheels' timing and the yaw drift while moving.

    The dead band (one over the runs) and each run's response (``_timing``), then each
    run's gains at those (``_drive``); the response is the runs' mean. The ± of the gains
    is the jackknife's over runs (frame pairs of one run are not independent), of the
    response the runs' spread; the drift's bound is from the spread of the runs' drifts,
    the gains' spread from the forward gains' (each run fixes its own). The latency is the
    calibration's: frame pairs 1.5 s apart show the latency and the response only as their
    sum (a dead time and a time constant both delay the travel a window sees), so the
    response is fitted at the calibrated latency and holds what the latency is off by.
    """
    plain = [_odometry(r) for r in runs]  # at calibration: the frame pairs' first guess
    wins = [_windows(r, o) for r, o in zip(runs, plain, strict=True)]
    pairs = sum(len(w) for w in wins)
    if pairs < 10:
        raise LogError(f"{runs[0].path}: fewer than 10 stretches with two still balls in view: "
                       "the drive cannot be fitted")
    kept = [k for k, w in enumerate(wins) if w]
    band, responses = _timing([runs[k] for k in kept], [wins[k] for k in kept], noise_per_m)
    per = [(_odometry(runs[k], dead_band=band, response_time_s=t)[1], wins[k])
           for k, t in zip(kept, responses, strict=True)]
    gains, each, _ = _drive(per, noise_per_m)
    n = len(per)
    if n > 1:
        rest = np.array([_drive(per[:i] + per[i + 1:], noise_per_m)[0] for i in range(n)])
        pm = np.sqrt((n - 1) / n * ((rest - rest.mean(axis=0)) ** 2).sum(axis=0))
    else:
        pm = np.zeros(3)
    drifts = np.degrees(each[:, 3])
    bound = math.sqrt(3.0 * float(np.mean(drifts ** 2)))  # a drift drawn in ±Y: E[d²] = Y²/3
    out = {f"gain_{axis}": Estimate(float(gains[k]), float(pm[k]), pairs)
           for k, axis in enumerate(("forward", "lateral", "turn"))}
    response = _mean_pm(responses)
    step = RESPONSES[1] - RESPONSES[0]
    # the gains' spread from run to run, by the forward gain's (each run fixes its own to a
    # fraction of a per cent): a gain drawn in 1 ± s has a standard deviation of s / √3
    spread = math.sqrt(3.0) * float(np.std(each[:, 0], ddof=1) / np.mean(each[:, 0])) \
        if n > 1 else 0.0
    out["gain_spread"] = Estimate(spread, spread / math.sqrt(2 * max(1, n - 1)), n)
    return {**out, "yaw_drift_deg_s": Estimate(bound, bound / math.sqrt(2 * n), n),
            "dead_band": Estimate(band, DEAD_BANDS[1] - DEAD_BANDS[0], pairs),
            "response_time_s": Estimate(response.value, max(response.pm, step / 2), n)}


# -- the mounting -------------------------------------------------------------------------
def fit_mounting(runs: list[RunData]) -> dict[str, Estimate]:
    """The floor fit's pitch, roll and height against the configured mounting, per run."""
    per: dict[str, list[float]] = {"pitch": [], "roll": [], "height": []}
    for run in runs:
        cam = run.run["settings"]["camera"]
        floors = [r["observation"]["floor"] for r in _fresh(run)
                  if r["observation"]["floor"] is not None
                  and r["observation"]["floor"]["source"] == "fitted"]
        if len(floors) < 5:
            continue
        per["pitch"].append(math.degrees(statistics.median(f["pitch_rad"] for f in floors))
                            - cam["pitch_deg"])
        per["roll"].append(math.degrees(statistics.median(f["roll_rad"] for f in floors))
                           - cam["roll_deg"])
        per["height"].append(statistics.median(f["height_m"] for f in floors)
                             - cam["mount_height_m"])
    if not per["pitch"]:
        return {}
    out = {}
    for name, unit in (("pitch", "deg"), ("roll", "deg"), ("height", "m")):
        values = per[name]
        out[f"mount_{name}_offset_{unit}"] = _mean_pm(values)
        spread = math.sqrt(3.0) * statistics.stdev(values) if len(values) > 1 else 0.0
        out[f"mount_{name}_{unit}"] = Estimate(spread, 0.0, len(values))
    return out


# -- the whole fit --------------------------------------------------------------------------
FITTED = ("camera_latency_min_s", "camera_latency_max_s", "camera_latency_jitter_s",
          "frame_drop", "stalls_per_min", "stall_max_s", "miss", "false_blobs",
          "gain_forward", "gain_lateral", "gain_turn", "gain_spread", "yaw_drift_deg_s",
          "dead_band", "response_time_s",
          "mount_pitch_offset_deg", "mount_roll_offset_deg", "mount_height_offset_m",
          "mount_pitch_deg", "mount_roll_deg", "mount_height_m", "range_noise_per_m")


def learned_gains(runs: list[RunData]) -> dict[str, Estimate]:
    """The gains the pose filter learned in the runs, over the runs ± its standard error.

    The filter reads every sighting, through its contact and timing models, but starts
    each run at the calibration (1 ± ``drive.gain_sigma``, its variance growing by
    ``localise.gain_walk_per_s``), so an axis a run seldom drives ends near it. Each run's
    last gain and σ are freed of that start (a Gaussian's posterior divided by its prior:
    what the sightings alone said, and how sure), then weighed over the runs
    (``_runs_mean``). A log without σ gives the plain mean.
    """
    values: list[list[float]] = [[], [], []]
    variances: list[list[float]] = [[], [], []]
    for run in runs:
        last = run.ticks[-1]
        sigma = last.get("gains_sigma")
        behaviours = run.run["settings"]["behaviours"]
        prior = behaviours["drive"]["gain_sigma"] ** 2 + behaviours["localise"][
            "gain_walk_per_s"] * (float(last["clock"]) - float(run.ticks[0]["clock"]))
        for k, gain in enumerate(last.get("gains") or (1.0, 1.0, 1.0)):
            if sigma is None:
                values[k].append(float(gain))
                variances[k].append(math.inf)
                continue
            info = 1.0 / max(float(sigma[k]) ** 2, 1e-12) - 1.0 / prior
            if info <= 1e-9:
                continue  # the sightings said nothing of this axis
            values[k].append((float(gain) / float(sigma[k]) ** 2 - 1.0 / prior) / info)
            variances[k].append(1.0 / info)
    out = {}
    for k, axis in enumerate(("forward", "lateral", "turn")):
        if values[k]:
            mean, se = _runs_mean(np.array(values[k]), np.array(variances[k]))
            out[f"gain_{axis}"] = Estimate(mean, se, len(values[k]))
    return out


def _together(a: Estimate, b: Estimate) -> Estimate:
    """Two estimates of one value as one, each weighed by its inverse variance."""
    if a.pm <= 0 or b.pm <= 0:
        return a if a.pm <= 0 else b
    wa, wb = 1.0 / a.pm ** 2, 1.0 / b.pm ** 2
    return Estimate((wa * a.value + wb * b.value) / (wa + wb), math.sqrt(1.0 / (wa + wb)),
                    a.n + b.n)


def fit_world(runs: list[RunData], base: WorldProfile) -> Fit:
    """The world the logs show, over ``base`` for what they cannot show.

    The range noise fitted is all the jitter seen (the simulator's perception model adds
    about 0.0007 m/m of its own, well inside its ±). Each drive gain is two estimates
    weighed as one: the frame pairs' (``fit_drive``: independent of the controller, but
    from few stretches of a sideways or turning drive with two balls kept in view) and the
    pose filter's (``learned_gains``: every sighting, but drawn toward the calibration on
    an axis seldom driven). On tuning logs of robots with known gains, each alone was off
    by up to 14 % on some axis; together within 3 % (docs/evaluation.md, #51).
    """
    for run in runs:
        check(run)
    noise = fit_range_noise(runs)
    jitter = noise["range_noise_per_m"].value if noise else 0.006
    est = {**fit_camera(runs), **fit_detection(runs), **fit_drive(runs, jitter),
           **fit_mounting(runs), **noise}
    filtered = learned_gains(runs)
    sources = {k: (est[k], filtered[k]) for k in filtered}
    est.update({k: _together(*pair) for k, pair in sources.items()})
    values: dict[str, Any] = {"gain_bias": 1.0}
    for name in FITTED:
        if name in est:
            meta = next(f for f in dataclasses.fields(WorldProfile) if f.name == name).metadata
            lo, hi = meta["range"]
            if name == "response_time_s":  # a world's 0 is "the simulator's own": none is 1 ms
                lo = 0.001
            values[name] = min(hi, max(lo, float(est[name].value)))
    return Fit(len(runs), est, dataclasses.replace(base, **values), sources)


def overlay(fit: Fit) -> dict[str, Any]:
    """The --config overlay of the fitted world (``--world FILE`` or ``--world fitted``)."""
    profile = {k: (round(v, 6) if isinstance(v, float) else v)
               for k, v in dataclasses.asdict(fit.profile).items()}
    return {"sim": {"world": "fitted", "worlds": {"fitted": profile}}}


UNITS = {"s": "s", "deg": "deg", "m": "m", "per_m": "m/m", "min": "1/min"}


def table(fit: Fit, base_name: str, base: WorldProfile) -> str:
    """The fitted values beside the base world's, one line each."""
    lines = [f"{'key':28} {'fitted':>10} {'±':>8} {base_name:>10}  (from {fit.logs} logs)"]
    for name in FITTED:
        if name not in fit.estimates:
            continue
        e = fit.estimates[name]
        lines.append(f"{name:28} {e.value:10.4f} {e.pm:8.4f} {getattr(base, name):10.4f}")
    mean = fit.estimates["camera_latency_mean_s"]
    lines.append(f"{'camera latency (mean)':28} {mean.value:10.4f} {mean.pm:8.4f} "
                 f"{(base.camera_latency_min_s + base.camera_latency_max_s) / 2:10.4f}")
    for name, (pairs, filtered) in fit.sources.items():
        lines.append(f"{name + ' from':28} frame pairs {pairs.value:.3f} ± {pairs.pm:.3f}, "
                     f"the pose filter {filtered.value:.3f} ± {filtered.pm:.3f}")
    kept = [f.name for f in dataclasses.fields(WorldProfile)
            if f.name not in FITTED and f.name != "gain_bias"]
    lines.append(f"kept from {base_name}: {', '.join(kept)}")
    return "\n".join(lines)
