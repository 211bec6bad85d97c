"""``corral calibrate-intake``: the roller measured by the camera, one ball pushed again and again.

    Calibrate intake (Parallel)
    ├── Confirm balls
    ├── Dead-reckon the travel (the commands sent, as calibrated)
    └── Safely
        ├── Safety guard: fresh observation and link up, else Stop (a push cut short is
        │       made again once it lets go: the pushes counted stay counted)
        └── Pushes (Sequence, memory): for each band of behaviours.intake, at its pace,
            pushes_per_band times:
            └── counted? else each try (1 + retries), else move on; each step once
                │       (a halt resumes where it stopped):
                ├── Line up: the ball ahead at the run-up's distance, centred (waits
                │       for one: the user puts it there)
                ├── Push at the band's pace, mouth down, past the mouth's middle
                ├── Back to the push's start
                ├── Look for it refused: a blue ball ahead of the mouth or beside
                ├── refused? else: forward, let it out, back, and see it come out (in)
                └── Counted?

The ball let out lands where the push began, so the next push starts from it with no
hand; a refused ball is pushed from where it rolled. Each push counts in or out only on
what the camera saw: a ball seen refused, or seen again when let out. The counts update
the prior (``behaviours.intake``) as the mission's own learning does, and the posterior
is the overlay: the mission then starts from this roller, not one not yet measured.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import py_trees
from py_trees.behaviours import Success
from py_trees.common import OneShotPolicy, ParallelPolicy, Status
from py_trees.composites import Parallel, Selector, Sequence
from py_trees.decorators import Inverter, OneShot

from corral.behaviours.algorithms.intake import UNDER_EDGE, CountedPush, IntakeBelief, measured
from corral.behaviours.blackboard import INTAKE_PUSHES
from corral.behaviours.calibrate_intake import (
    ConfirmIn,
    Counted,
    DeadReckon,
    DriveAlong,
    LetOut,
    LineUp,
    LookForRefused,
    PushAt,
    Refused,
)
from corral.behaviours.safety import SafeToMove, Stop
from corral.behaviours.settings import IntakeSettings
from corral.behaviours.view import ConfirmBalls
from corral.sim.contacts import push_in
from corral.sim.scenario import Scenario, ScenarioBall, generate
from corral.sim.world import Event, World
from corral.trees.run.simulate import SimPerceive, Timing, sim_link
from corral.trees.runner import Runner
from corral.trees.settings import Settings
from corral.trees.tools import calibrate_drive

if TYPE_CHECKING:
    from corral.trees.run.robot import RobotLoop

class CalibrateIntakeError(RuntimeError):
    """The calibration could not finish; the message is one line, and nothing is written."""


def paces(settings: Settings) -> list[float]:
    """The meeting speed of each band's pushes, m/s: the pace the mission pushes at in it.

    Each band's fastest less ``UNDER_EDGE``'s margin, at most the drive's full forward speed.
    """
    top = settings.behaviours.drive.forward_full_mps
    return [min(edge * UNDER_EDGE, top) for edge in settings.behaviours.intake.bands_mps]


def planned_pushes(settings: Settings) -> list[float]:
    """Each push's pace, in order: the slowest band's first."""
    return [pace for pace in paces(settings)
            for _ in range(settings.calibrate_intake.pushes_per_band)]


def calibrate_intake_tree(settings: Settings) -> py_trees.behaviour.Behaviour:
    """The calibration's tree (see the drawing above)."""
    parts, test = settings.behaviours, settings.calibrate_intake
    drive, arena = parts.drive, parts.arena
    front = arena.body_length_m / 2 + settings.detector.ball_diameter_m / 2  # a ball's
    # centre ahead of the body's front: where the looks beyond the mouth begin
    safe = SafeToMove(parts.safety)
    guard = Sequence("Safety guard", memory=False, children=[
        Inverter("Unsafe?", safe), Stop("Stop", why=safe)])

    def once(step: py_trees.behaviour.Behaviour) -> py_trees.behaviour.Behaviour:
        return OneShot(f"Once: {step.name}", step, OneShotPolicy.ON_SUCCESSFUL_COMPLETION)

    def attempt(k: int, pace: float, name: str) -> py_trees.behaviour.Behaviour:
        let_out = Sequence(f"Let it out: {name}", memory=True, children=[once(step) for step in (
            DriveAlong(f"Forward to let it out: {name}", test.start_m - test.drop_m,
                       test.back_speed, drive),
            LetOut(f"Let it out: {name}", test.let_out_s),
            DriveAlong(f"Back from it: {name}", 0.0, test.back_speed, drive),
            ConfirmIn(f"See it come out: {name}", k, pace, test,
                      (front, test.far_m, 2 * arena.mouth_half_width_m), "in", "unclear"))])
        return Sequence(f"Make {name}", memory=True, children=[*(once(step) for step in (
            LineUp(f"Line up: {name}", test, drive),
            PushAt(name, pace, test, arena, drive),
            DriveAlong(f"Back to the start: {name}", 0.0, test.back_speed, drive),
            LookForRefused(f"Look for it refused: {name}", k, pace, test,
                           (front, math.inf, test.refused_wide_m), "refused", None))),
            Selector(f"Refused? else let it out: {name}", memory=False,
                     children=[Refused(k), let_out]),
            Counted(k)])

    def push(k: int, pace: float) -> py_trees.behaviour.Behaviour:
        name = f"push {k + 1} at {pace:.2f} m/s"
        tries = [attempt(k, pace, name if a == 0 else f"{name}, try {a + 1}")
                 for a in range(test.retries + 1)]
        return Selector(name, memory=False, children=[
            Counted(k), *tries, Success(f"Move on: {name} not counted")])

    pushes = Sequence("Pushes", memory=True, children=[
        push(k, pace) for k, pace in enumerate(planned_pushes(settings))])
    safely = Selector("Safely", memory=False, children=[guard, pushes])
    return Parallel("Calibrate intake", policy=ParallelPolicy.SuccessOnSelected(
        [safely], synchronise=False), children=[
            ConfirmBalls(settings.confirm, drive), DeadReckon(drive), safely])


@dataclass(frozen=True)
class CalibrateIntakeRun:
    """One calibration's outcome: the pushes counted, and in the simulator the truth beside."""

    pushes: tuple[CountedPush, ...]
    belief: IntakeBelief
    prior: IntakeBelief
    intake: IntakeSettings  # behaviours.intake with the belief as its prior: the overlay's
    sim_time_s: float = 0.0
    truth: tuple[str, ...] | None = None  # in the simulator: each push's outcome, the world's
    true_taken: tuple[float, ...] | None = None  # ... and each band's true chance at its pace


def _result(settings: Settings, pushes: list[CountedPush], sim_time_s: float = 0.0,
            truth: tuple[str, ...] | None = None,
            true_taken: tuple[float, ...] | None = None) -> CalibrateIntakeRun:
    counted = [p for p in pushes if p.outcome != "unclear"]
    if not counted:
        raise CalibrateIntakeError("calibrate-intake: no push was counted (the ball was never "
                                   "seen after a push); nothing written")
    prior = IntakeBelief.prior(settings.behaviours.intake)
    belief = measured(prior, pushes)
    return CalibrateIntakeRun(tuple(pushes), belief, prior,
                              measured_intake(settings.behaviours.intake, belief), sim_time_s,
                              truth, true_taken)


def sim_scenario(settings: Settings, seed: int) -> Scenario:
    """Arena ``seed``'s world with one blue ball straight ahead of the robot, nothing else."""
    arena, test = generate(seed), settings.calibrate_intake
    x0 = test.sim_start_x_m
    return dataclasses.replace(arena, name=f"{arena.name}-intake-test", start=(x0, 0.0, 0.0),
                               balls=(ScenarioBall("blue", x0 + test.start_m, 0.0),))


def doing(runner: Runner) -> str:
    """What the running leaf is doing, in its own words."""
    leaves = [n for n in runner.root.iterate() if n.status == Status.RUNNING and not n.children
              and not isinstance(n, (ConfirmBalls, DeadReckon))]
    return "; ".join(f"{n.name}: {n.feedback_message}" for n in leaves) or "nothing running"


def world_outcome(events: list[Event], began: float, until: float) -> str:
    """The world's own account of the push begun at ``began``: its first contact before ``until``.

    ``none``: the push did not reach its ball.
    """
    for e in events:
        if began <= e.t < until and e.ball == 0 and e.kind in ("pickup", "refuse"):
            return "in" if e.kind == "pickup" else "refused"
    return "none"


ROOM_M = 0.6  # --sim: the robot this near a wall, or its ball, has wandered: set it back, m


def astray(world: World, scenario: Scenario) -> bool:
    """Whether the robot or its ball has wandered near a wall (the drive's heading drifts)."""
    def near(x: float, y: float, room: float) -> bool:
        return min(x, scenario.length - x, scenario.width / 2 - abs(y)) < room
    ball = world.balls[0]
    return near(world.pose[0], world.pose[1], ROOM_M) or \
        (ball.state == "floor" and near(ball.x, ball.y, ROOM_M / 2))


def run_in_sim(settings: Settings, seed: int, drive_first: bool = True) -> CalibrateIntakeRun:
    """The calibration on the simulated robot of arena ``seed`` (its roller as drawn).

    ``drive_first``: the drive measured first by calibrate-drive's moves on the same robot,
    as the README's bring-up does (the paces and the pushes' reach are as calibrated).

    A simulated user sets the robot back at its start and the ball ``start_m`` ahead (a
    few cm either side) when the robot has waited ``hand_s`` for it, or has wandered near
    a wall.
    """
    if drive_first:
        fit = calibrate_drive.run_in_sim(settings, seed).fit
        settings = dataclasses.replace(settings, behaviours=dataclasses.replace(
            settings.behaviours, drive=calibrate_drive.measured_drive(settings.behaviours.drive,
                                                                      fit)))
    scenario, test = sim_scenario(settings, seed), settings.calibrate_intake
    rng = np.random.default_rng([seed, 41])
    with sim_link(settings, scenario) as (robot, client):
        perceive = SimPerceive(settings, robot, None, Timing())
        runner = Runner(calibrate_intake_tree(settings), clock=lambda: robot.world.time,
                        perceive=perceive, send=client.send, link_healthy=lambda: client.healthy)
        waiting = [n for n in runner.root.iterate() if isinstance(n, LineUp)]
        world, placed = robot.world, -math.inf
        while True:
            status = runner.tick()
            if status == Status.SUCCESS:
                break
            if status == Status.FAILURE:
                raise CalibrateIntakeError("calibrate-intake: the pushes failed; nothing written")
            if world.time > test.sim_limit_s:
                done = sum(p.outcome != "unclear" for p in runner.watch.get(INTAKE_PUSHES))
                raise CalibrateIntakeError(
                    f"calibrate-intake: the pushes did not finish within {test.sim_limit_s:.0f} "
                    f"s of simulated time ({done} counted; at the end: {doing(runner)}); "
                    "nothing written")
            if world.time - placed > test.hand_s and any(
                    n.status == Status.RUNNING and (n.unseen_s() > test.hand_s or
                                                    astray(world, scenario)) for n in waiting):
                placed = world.time  # the user sets the robot back, and the ball ahead
                x, y, yaw = scenario.start
                off = float(rng.normal(0.0, 0.03))
                world.carry(x, y, yaw)
                world.place(0, x + test.start_m * math.cos(yaw) - off * math.sin(yaw),
                            y + test.start_m * math.sin(yaw) + off * math.cos(yaw))
            robot.advance()
        pushes = list(runner.watch.get(INTAKE_PUSHES))
        ends = [p.began for p in pushes[1:]] + [math.inf]
        truth = tuple(world_outcome(world.events, p.began, end)
                      for p, end in zip(pushes, ends, strict=True))
        profile = None if settings.sim.world == "ideal" else settings.sim.profile_for(seed)
        true_taken = tuple(push_in(settings.sim, profile, pace, 100, seed, test.push_past_m)
                           for pace in paces(settings))
        return _result(settings, pushes, world.time, truth, true_taken)


def run_on_robot(settings: Settings, loop_factory: Callable[..., RobotLoop],
                 stop_requested: Callable[[], bool]) -> CalibrateIntakeRun:
    """The calibration on the robot: ``loop_factory(root=..., until=...)`` is its RobotLoop."""
    def until(runner: Runner) -> str | None:
        return "a key was pressed" if stop_requested() else None
    loop = loop_factory(root=calibrate_intake_tree(settings), until=until)
    started = time.monotonic()
    outcome = loop.run()
    if outcome.status != "SUCCESS":
        raise CalibrateIntakeError(f"calibrate-intake: stopped: {outcome.reason or 'failed'}; "
                                   "the robot was stopped, nothing written")
    return _result(settings, list(loop.runner.watch.get(INTAKE_PUSHES)),
                   time.monotonic() - started)


def report(test: CalibrateIntakeRun) -> list[str]:
    """Each band's pushes and the roller learned from them, against the prior (and the truth)."""
    belief, prior = test.belief, test.prior
    lines = []
    for k, edge in enumerate(belief.edges):
        mine = [p for p in test.pushes if belief.band(p.speed_mps) == k]
        counts = {o: sum(p.outcome == o for p in mine) for o in ("in", "refused", "unclear")}
        mean, sigma = belief.reliability(edge)
        was, was_sigma = prior.reliability(edge)
        pace = f" at {mine[0].speed_mps:.2f} m/s" if mine else ""
        line = (f"band up to {edge:.2f} m/s{pace}: {counts['in']} in, {counts['refused']} "
                f"refused" + (f", {counts['unclear']} unclear" if counts["unclear"] else "")
                + f"; taken in {mean:.3f} ± {sigma:.3f} (before: {was:.3f} ± {was_sigma:.3f}")
        if test.true_taken is not None:
            line += f"; true {test.true_taken[k]:.2f}"
        lines.append(line + ")")
    if test.truth is not None:
        counted = [(p, t) for p, t in zip(test.pushes, test.truth, strict=True)
                   if p.outcome != "unclear"]
        agree = sum(p.outcome == t for p, t in counted)
        lines.append(f"the camera's count agreed with the world's on {agree} of {len(counted)} "
                     f"pushes counted ({test.sim_time_s:.0f} s simulated)")
    return lines


def measured_intake(configured: IntakeSettings, belief: IntakeBelief) -> IntakeSettings:
    """``configured`` with the measured roller as its prior: what the overlay holds.

    Each band's chance within the prior's range, its weight the pushes the belief counts.
    """
    return dataclasses.replace(
        configured,
        prior_taken=tuple(min(0.999, max(0.01, belief.reliability(e)[0])) for e in belief.edges),
        prior_weight=tuple(i + o for i, o in zip(belief.ins, belief.outs, strict=True)))


def overlay(test: CalibrateIntakeRun) -> str:
    """The ``--config`` overlay: ``behaviours.intake``'s prior, now the roller measured."""
    intake = test.intake
    counted = sum(p.outcome != "unclear" for p in test.pushes)
    return ("# corral calibrate-intake: the roller as the camera counted it "
            f"({counted} pushes)\n"
            "behaviours:\n  intake:\n"
            f"    prior_taken: [{', '.join(f'{v:.4f}' for v in intake.prior_taken)}]\n"
            f"    prior_weight: [{', '.join(f'{v:.2f}' for v in intake.prior_weight)}]\n")


def write_overlay(path: Path, test: CalibrateIntakeRun) -> None:
    """Writes the overlay, or one line naming the file when it cannot be written."""
    try:
        path.write_text(overlay(test))
    except OSError as exc:
        raise CalibrateIntakeError(f"calibrate-intake: --out {path}: {exc.strerror}") from None
