"""``corral calibrate-drive``: the drive measured by the camera, from in front of the basket.

    Calibrate drive (Parallel)
    ├── Confirm balls (for the safety guard)
    ├── Measure the pose: each frame's pose from the two green balls
    └── Safely
        ├── Safety guard: fresh observation and link up, else Stop (a move cut short is
        │       made again once it lets go: the moves done stay done, on the blackboard)
        └── Moves (Sequence, memory)
            ├── Moves begun? else see both green balls (a few seconds, else the
            │       calibration fails)
            ├── Probes: short turns left and right, moves forward, back, left, right at
            │       the first speed: done? else back to the start on the axes probed
            │       right, hold still, make the probe (each pair cancels)
            ├── Wired as configured? (every probe went the way it was commanded, else the
            │       calibration stops: a reversed sign or swapped indices, one line an axis)
            ├── for each move (each way at each speed, axis by axis): done? else back
            │       to the start, hold still, make the move
            └── Ramp forward: the command rising slowly from 0 (the dead band)

Going back to the start on an axis not yet probed would drive a miswired axis the wrong
way: the probes come first, the turn's first so that the heading is held after them;
they are too short for a miswired one to lose the green balls, and the fit leaves them out. Each
move returns to where it began, so the robot stays within about ``travel_m`` of its start.
The fit (behaviours/algorithms/calibrate_drive.py) gives ``behaviours.drive``, graded by R² and
RMSE per axis, and refused below the thresholds.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import os
import select
import termios
import threading
import time
import tty
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, TextIO

import py_trees
from py_trees.common import ParallelPolicy, Status
from py_trees.composites import Parallel, Selector, Sequence
from py_trees.decorators import Inverter

from corral.behaviours.algorithms.calibrate_drive import (
    DriveFit,
    FitError,
    Mistake,
    fit_drive,
    wiring_mistakes,
)
from corral.behaviours.blackboard import DRIVE_MOVES, DRIVE_POSES
from corral.behaviours.calibrate_drive import (
    MeasurePose,
    MoveDone,
    MovesBegun,
    ReturnToStart,
    SeeGreens,
    TimedMove,
    WiredAsConfigured,
)
from corral.behaviours.drive import DriveCalibration
from corral.behaviours.safety import SafeToMove, Stop
from corral.behaviours.settings import CalibrateDriveSettings
from corral.behaviours.view import ConfirmBalls
from corral.sim.faults import Faults
from corral.sim.scenario import Scenario, generate
from corral.transport.codec import FrameMap
from corral.trees.run.simulate import SimPerceive, Timing, sim_link
from corral.trees.runner import Runner
from corral.trees.settings import Settings

if TYPE_CHECKING:
    from corral.trees.run.robot import RobotLoop


class CalibrateDriveError(RuntimeError):
    """The calibration could not finish; the message is one line, and nothing is written."""


def planned_moves(settings: Settings, probes: bool = False
                  ) -> list[tuple[str, str, float, float]]:
    """(name, axis, command, hold s) of each move, in order: each way, at each speed.

    With ``probes``, the short probes instead: each way on each axis at the first speed,
    the turn's first (so that the heading can be held while the others are probed), each
    short enough that a miswired one keeps both green balls in view.
    """
    test, drive = settings.calibrate_drive, settings.behaviours.drive
    full = {"forward": drive.forward_full_mps, "left": drive.lateral_full_mps,
            "turn": drive.turn_full_deg_s}
    amount = {"forward": test.probe_m, "left": test.probe_m, "turn": test.probe_deg} \
        if probes else {"forward": test.travel_m, "left": test.travel_m, "turn": test.turn_deg}
    words = {"forward": ("forward", "back"), "left": ("left", "right"),
             "turn": ("turn left", "turn right")}
    axes, speeds = (("turn", "forward", "left"), test.speeds[:1]) if probes else \
        (("forward", "left", "turn"), test.speeds)
    out = []
    for axis in axes:
        for speed in speeds:
            hold = amount[axis] / (full[axis] * speed)
            for word, sign in zip(words[axis], (1.0, -1.0), strict=True):
                name = f"{'probe ' if probes else ''}{word} at {speed:.2f}"
                out.append((name, axis, sign * speed, hold))
    return out


def calibrate_drive_tree(settings: Settings) -> py_trees.behaviour.Behaviour:
    """The calibration's tree (see the drawing above)."""
    parts, test = settings.behaviours, settings.calibrate_drive
    safe = SafeToMove(parts.safety)
    guard = Sequence("Safety guard", memory=False, children=[
        Inverter("Unsafe?", safe), Stop("Stop", why=safe)])
    def step(name: str, axis: str, command: float, hold: float,
             kind: str = "move") -> py_trees.behaviour.Behaviour:
        back = ReturnToStart(f"Back to the start: {name}", parts.drive,
                             trusted_after_s=test.rest_s if kind == "probe" else None)
        return Selector(name, memory=False, children=[
            MoveDone(name),
            Sequence(f"Make {name}", memory=True, children=[
                back,
                TimedMove(f"Hold still: {name}", "forward", 0.0, 0.0, test.settle_s),
                TimedMove(name, axis, command, hold, test.settle_s, kind=kind)])])
    tree = Sequence("Moves", memory=True, children=[
        Selector("Green balls seen", memory=False, children=[MovesBegun(),
                                                               SeeGreens(parts.arena)]),
        Sequence("Probes", memory=True, children=[
            step(*move, kind="probe") for move in planned_moves(settings, probes=True)]),
        WiredAsConfigured(parts.drive, test.rest_s),
        *(step(*move) for move in planned_moves(settings)),
        step("ramp forward", "forward", test.ramp_command, test.ramp_s, kind="ramp")])
    safely = Selector("Safely", memory=False, children=[guard, tree])
    return Parallel("Calibrate drive", policy=ParallelPolicy.SuccessOnSelected(
        [safely], synchronise=False), children=[
            ConfirmBalls(settings.confirm, parts.drive), MeasurePose(parts.arena), safely])


@dataclass(frozen=True)
class CalibrateDriveRun:
    """One calibration's outcome: the fit, and in the simulator the truth beside it."""

    fit: DriveFit
    truth: DriveCalibration | None = None
    sim_time_s: float = 0.0
    true_farthest_m: float | None = None  # in the simulator: how far the body really went
    true_dead_band: float | None = None  # in the simulator: the world's dead band


def _fit(runner: Runner, test: CalibrateDriveSettings) -> DriveFit:
    try:
        fit = fit_drive(list(runner.watch.get(DRIVE_MOVES)), list(runner.watch.get(DRIVE_POSES)),
                        test.rest_s)
    except FitError as exc:
        raise CalibrateDriveError(f"calibrate-drive: {exc}; nothing written") from None
    poor = poor_axes(fit, test)
    if poor:
        raise CalibrateDriveError(f"calibrate-drive: the fitted drive does not explain the moves: "
                                  f"{'; '.join(poor)} (a stall, a slipping wheel or a wrong pose "
                                  "mid-move?); nothing written")
    return fit


def poor_axes(fit: DriveFit, test: CalibrateDriveSettings) -> list[str]:
    """Each axis whose fit is below the thresholds (``calibrate_drive.min_r2``, ``max_rmse_*``).

    The RMSE may be at most ``max_noise_ratio`` times the poses' jitter at rest: the model's
    misses beyond the camera's own are the drive not doing what the model says (a stall,
    a slipping wheel), whatever the camera's noise.
    """
    poor = []
    for label, axis, limit, floor, unit in (
            ("forward", fit.forward, test.max_rmse_m, test.rmse_floor_m, "m"),
            ("sideways", fit.left, test.max_rmse_m, test.rmse_floor_m, "m"),
            ("turn", fit.turn, test.max_rmse_deg, test.rmse_floor_deg, "deg")):
        limit = min(limit, max(floor, test.max_noise_ratio * axis.rest_noise))
        if axis.r2 < test.min_r2 or axis.rmse > limit:
            poor.append(f"{label} R² {axis.r2:.2f} (at least {test.min_r2:.2f}), RMSE "
                        f"{axis.rmse:.3f} {unit} (at most {limit:.3f} {unit}: "
                        f"{test.max_noise_ratio:g} × the jitter at rest, within "
                        f"{floor:g}-{test.max_rmse_m if unit == 'm' else test.max_rmse_deg:g})")
    return poor


WENT = {("forward", -1): "drove backward", ("left", -1): "moved right",
        ("turn", -1): "turned clockwise", ("forward", 1): "drove forward",
        ("left", 1): "moved left", ("turn", 1): "turned counter-clockwise"}
ASKED = {"forward": "a forward", "left": "a leftward", "turn": "a counter-clockwise"}


def wiring_lines(mistakes: list[Mistake], fmap: FrameMap) -> list[str]:
    """One line per miswired axis: what the robot did, and the ``myrio.frame`` fix."""
    lines = []
    for m in mistakes:
        index = f"myrio.frame.{m.axis}_index ({getattr(fmap, f'{m.axis}_index')})"
        if m.moved == "none":
            lines.append(f"{m.axis}: the robot did not move for {ASKED[m.axis]} command; "
                         f"check {index} and the wheels' power")
        elif m.moved == m.axis:
            sign = getattr(fmap, f"{m.axis}_sign")
            lines.append(f"{m.axis}: the robot {WENT[m.axis, -1]} for {ASKED[m.axis]} "
                         f"command; set myrio.frame.{m.axis}_sign: {-sign}")
        else:
            other = f"myrio.frame.{m.moved}_index ({getattr(fmap, f'{m.moved}_index')})"
            lines.append(f"{m.axis}: the robot {WENT[m.moved, m.sign]} for {ASKED[m.axis]} "
                         f"command; {index} and {other} look swapped: swap them")
    return lines


def failed_because(runner: Runner, settings: Settings) -> str:
    """Why the calibration's tree failed, in the words of the behaviour that failed.

    A wiring mistake is one line per axis, each naming the ``myrio.frame`` key to fix.
    """
    for node in runner.root.iterate():
        if isinstance(node, WiredAsConfigured) and node.status == Status.FAILURE:
            probes = [m for m in runner.watch.get(DRIVE_MOVES) if m.probe]
            mistakes = wiring_mistakes(probes, list(runner.watch.get(DRIVE_POSES)),
                                       settings.calibrate_drive.rest_s,
                                       settings.behaviours.drive.full_speeds())
            return "\n".join(wiring_lines(mistakes, settings.myrio.frame))
        if isinstance(node, SeeGreens) and node.status == Status.FAILURE:
            return "both green balls must be in view, about 1.6 m ahead"
        if isinstance(node, ReturnToStart) and node.status == Status.FAILURE:
            return f"a pose from the green balls is wrong ({node.feedback_message})"
    return "the moves failed"


def sim_scenario(settings: Settings, seed: int) -> Scenario:
    """Arena ``seed`` with the robot placed in front of the basket, facing it."""
    arena = generate(seed)
    return dataclasses.replace(arena, name=f"{arena.name}-drive-test",
                               start=(settings.calibrate_drive.sim_start_x_m, 0.0, math.pi))


def sim_truth(settings: Settings, scenario: Scenario) -> DriveCalibration:
    """The simulated robot's true drive: the world's, times the gains its seed draws."""
    sim = settings.sim
    faults = None if sim.world == "ideal" else Faults(
        sim.profile_for(scenario.seed), scenario.seed, (scenario.length, scenario.width),
        sim.wall_height_m)
    gains = faults.gains if faults is not None else (1.0, 1.0, 1.0)
    return DriveCalibration(  # known exactly: no σ; the world's robot has no controller's loop
        forward_full_mps=sim.forward_full_mps * gains[0],
        lateral_full_mps=sim.lateral_full_mps * gains[1],
        turn_full_deg_s=sim.turn_full_deg_s * gains[2],
        response_time_s=sim.response_s(faults.p if faults is not None else None),
        latency_s=0.0 if faults is None else faults.latency_s,
        dead_band=0.0 if faults is None else faults.p.dead_band,
        gain_sigma=0.0, response_sigma_s=0.0, loop_delay_s=0.0)


def run_in_sim(settings: Settings, seed: int) -> CalibrateDriveRun:
    """The calibration on the simulated robot of arena ``seed`` (its drive as drawn)."""
    scenario = sim_scenario(settings, seed)
    with sim_link(settings, scenario) as (robot, client):
        perceive = SimPerceive(settings, robot, None, Timing())
        runner = Runner(calibrate_drive_tree(settings), clock=lambda: robot.world.time,
                        perceive=perceive, send=client.send, link_healthy=lambda: client.healthy)
        limit = settings.calibrate_drive.sim_limit_s
        farthest = 0.0
        while True:
            status = runner.tick()
            farthest = max(farthest, math.dist(robot.world.pose[:2], scenario.start[:2]))
            if status.name == "FAILURE":
                raise CalibrateDriveError(f"calibrate-drive: {failed_because(runner, settings)}; "
                                          "nothing written")
            if status.name == "SUCCESS":
                break
            if robot.world.time > limit:
                raise CalibrateDriveError(f"calibrate-drive: the moves did not finish within "
                                          f"{limit:.0f} s of simulated time; nothing written")
            robot.advance()
        band = 0.0 if settings.sim.world == "ideal" else \
            settings.sim.profile_for(scenario.seed).dead_band
        return CalibrateDriveRun(_fit(runner, settings.calibrate_drive),
                                 sim_truth(settings, scenario), robot.world.time, farthest, band)


def run_on_robot(settings: Settings, loop_factory: Callable[..., RobotLoop],
                 stop_requested: Callable[[], bool]) -> CalibrateDriveRun:
    """The calibration on the robot: ``loop_factory(root=..., until=...)`` is its RobotLoop."""
    def until(runner: Runner) -> str | None:
        return "a key was pressed" if stop_requested() else None
    loop = loop_factory(root=calibrate_drive_tree(settings), until=until)
    started = time.monotonic()
    outcome = loop.run()
    if outcome.status == "FAILURE":
        why = failed_because(loop.runner, settings)
        raise CalibrateDriveError(f"calibrate-drive: {why}; the robot was stopped, nothing written")
    if outcome.status != "SUCCESS":
        raise CalibrateDriveError(f"calibrate-drive: stopped: {outcome.reason}; the robot was "
                                  "stopped, nothing written")
    return CalibrateDriveRun(_fit(loop.runner, settings.calibrate_drive),
                             None, time.monotonic() - started)


def report(test: CalibrateDriveRun, configured: DriveCalibration) -> list[str]:
    """The measured drive against the configured one (and the truth, in the simulator)."""
    fit, truth = test.fit, test.truth
    rows = [("forward at full scale", "m/s", fit.forward.speed, fit.forward.uncertainty,
             configured.forward_full_mps, None if truth is None else truth.forward_full_mps),
            ("sideways at full scale", "m/s", fit.left.speed, fit.left.uncertainty,
             configured.lateral_full_mps, None if truth is None else truth.lateral_full_mps),
            ("turn at full scale", "deg/s", fit.turn.speed, fit.turn.uncertainty,
             configured.turn_full_deg_s, None if truth is None else truth.turn_full_deg_s),
            ("response time", "s", fit.response_time_s, fit.response_uncertainty_s,
             configured.response_time_s, None if truth is None else truth.response_time_s)]
    lines = []
    quality = [fit.forward, fit.left, fit.turn, None]
    for (label, unit, value, spread, was, real), axis in zip(rows, quality, strict=True):
        line = f"{label:24s} {value:7.3f} ± {spread:.3f} {unit:5s} (configured {was:.3f}"
        if real:
            line += f"; true {real:.3f}, off {100 * (value / real - 1):+.1f} %"
        line += ")"
        if axis is not None:
            line += f"  R² {axis.r2:.3f}, RMSE {axis.rmse:.3f} {'deg' if unit == 'deg/s' else 'm'}"
        lines.append(line)
    went = f"{fit.farthest_m:.2f} m" if test.true_farthest_m is None else \
        f"{fit.farthest_m:.2f} m (truly {test.true_farthest_m:.2f} m)"
    dead = f"{1000 * fit.dead_time_s:.0f} ms"
    if fit.raw_dead_time_s < 0:
        dead += (f" (the best fit was {1000 * fit.raw_dead_time_s:.0f} ms, before the command: "
                 "taken as 0; the frames' stamps may be late)")
    lines.append(f"the command's dead time {dead}; at rest the robot was at most {went} from "
                 "its start")
    if fit.dead_band is not None:
        true_band = "" if test.true_dead_band is None else f" (true {test.true_dead_band:.3f})"
        lines.append(f"dead band: the robot first moved at a forward command of "
                     f"{fit.dead_band:.3f}{true_band}; the overlay carries it (the odometry "
                     "takes smaller commands as no motion)")
    if fit.coupling:
        cells = ["  ".join(f"{v:+.3f}" for v in row) for row in fit.coupling]
        lines.append("cross-coupling, travel per unit commanded (rows: forward, left, turn "
                     "commanded; columns: forward, left, turn went): " + " | ".join(cells))
    if fit.skipped:
        lines.append(f"not measured (both green balls not seen enough at rest): "
                     f"{', '.join(fit.skipped)}")
    return lines


GAIN_SIGMA_FLOOR = 0.03
"""A calibrated gain is never known better than this (fraction): the battery and the floor
change it after the moves, and the fit's own uncertainty does not see them."""
RESPONSE_SIGMA_FLOOR_S = 0.02
"""... nor a calibrated response time better than this, s."""


def measured_drive(configured: DriveCalibration, fit: DriveFit) -> DriveCalibration:
    """``configured`` with what the fit measured: what the overlay holds.

    With the fit's own uncertainty (``gain_sigma``, ``response_sigma_s``): the pose filter's
    priors, so a calibrated robot starts sure of its drive and an uncalibrated one does not.
    """
    gain_sigma = max(GAIN_SIGMA_FLOOR, *(axis.uncertainty / axis.speed
                                         for axis in (fit.forward, fit.left, fit.turn)))
    return dataclasses.replace(
        configured, forward_full_mps=round(fit.forward.speed, 4),
        lateral_full_mps=round(fit.left.speed, 4), turn_full_deg_s=round(fit.turn.speed, 3),
        response_time_s=round(fit.response_time_s, 3),
        latency_s=round(max(0.0, fit.dead_time_s), 3),
        dead_band=configured.dead_band if fit.dead_band is None else round(fit.dead_band, 3),
        gain_sigma=round(gain_sigma, 4),
        response_sigma_s=round(max(RESPONSE_SIGMA_FLOOR_S, fit.response_uncertainty_s), 4))


def overlay(fit: DriveFit) -> str:
    """The ``--config`` overlay with the measured ``behaviours.drive`` (``measured_drive``)."""
    d = measured_drive(DriveCalibration(1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0), fit)
    return ("# corral calibrate-drive: the drive as the camera measured it\n"
            "behaviours:\n  drive:\n"
            f"    forward_full_mps: {d.forward_full_mps:.4f}\n"
            f"    lateral_full_mps: {d.lateral_full_mps:.4f}\n"
            f"    turn_full_deg_s: {d.turn_full_deg_s:.3f}\n"
            f"    response_time_s: {d.response_time_s:.3f}\n"
            f"    latency_s: {d.latency_s:.3f}\n"
            + ("" if fit.dead_band is None else f"    dead_band: {d.dead_band:.3f}\n")
            + f"    gain_sigma: {d.gain_sigma:.4f}\n"
            f"    response_sigma_s: {d.response_sigma_s:.4f}\n")


def write_overlay(path: Path, fit: DriveFit) -> None:
    """Writes the overlay, or one line naming the file when it cannot be written."""
    try:
        path.write_text(overlay(fit))
    except OSError as exc:
        raise CalibrateDriveError(f"calibrate-drive: --out {path}: {exc.strerror}") from None


@contextlib.contextmanager
def any_key_stops(stream: TextIO) -> Iterator[Callable[[], bool]]:
    """Whether a key was pressed on ``stream`` (a terminal: raw mode, restored after)."""
    pressed = threading.Event()
    if not stream.isatty():
        yield pressed.is_set
        return
    fd = stream.fileno()
    saved = termios.tcgetattr(fd)
    done = threading.Event()

    def watch() -> None:
        while not done.is_set():
            if select.select([fd], [], [], 0.05)[0]:
                os.read(fd, 1)
                pressed.set()
                return
    tty.setcbreak(fd)
    thread = threading.Thread(target=watch, name="any key", daemon=True)
    thread.start()
    try:
        yield pressed.is_set
    finally:
        done.set()
        thread.join(1.0)
        termios.tcsetattr(fd, termios.TCSADRAIN, saved)
