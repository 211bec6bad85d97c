"""``corral sim``: the mission tree in the embedded world, exactly as on the robot.

Through a frame source and the real myRIO client on loopback, as on the robot.
"""

from __future__ import annotations

import contextlib
import dataclasses
import json
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any, Literal

from corral.behaviours.algorithms.intake import push_speed_mps
from corral.behaviours.blackboard import (
    BALLS,
    CONTACTS,
    DELIVERED,
    DRIVE_GAINS,
    HELD,
    PLAN,
    POSE,
    POSE_COV,
    RED_MEMORY,
    ROUTE,
)
from corral.perception.detector import Detector
from corral.perception.geometry import Pose2
from corral.perception.observation import Observation
from corral.sim.camera import Gates
from corral.sim.oracle import envelope, kinematic_s
from corral.sim.robot import SimulatedRobot
from corral.sim.scenario import Scenario
from corral.sim.trajectory import draw_trajectory
from corral.transport.client import MyRioClient
from corral.transport.codec import MotionCommand
from corral.transport.local import LocalLink
from corral.trees.logs.runlog import ArenaBall, RunLog, tick_view
from corral.trees.logs.ticklog import run_record
from corral.trees.mission import command_filters, create_mission_tree
from corral.trees.runner import Runner, stage_of
from corral.trees.settings import Settings
from corral.trees.tools.postmortem import (
    PostMortem,
    TickTrace,
    ball_honesty,
    contact_honesty,
    pose_honesty,
    post_mortem,
)


@dataclasses.dataclass
class Timing:
    """Wall-clock seconds per tick, for the benchmarks (never used to decide anything)."""

    render: list[float] = dataclasses.field(default_factory=list)
    detect: list[float] = dataclasses.field(default_factory=list)
    tree: list[float] = dataclasses.field(default_factory=list)
    frame_to_command: list[float] = dataclasses.field(default_factory=list)
    wall_s: float = 0.0


@dataclasses.dataclass
class SimResult:
    """What one simulated mission gives: its summary and its world."""
    summary: dict[str, Any]
    runner: Runner
    robot: SimulatedRobot
    timing: Timing
    stages: dict[str, float]  # simulated seconds that each stage ran (behaviours.base.STAGES)
    stage_bounds: dict[str, float] = dataclasses.field(default_factory=dict)
    # ... and the bound's share of each: its motion at the fastest pace (sim.oracle.kinematic_s)
    trace: list[TickTrace] = dataclasses.field(default_factory=list)
    failure: PostMortem | None = None  # why it failed (None: it succeeded)


def _fresh(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def _open_runlog(settings: Settings, scenario: Scenario, out: Path | None,
                 live: bool, live_host: str = "127.0.0.1") -> RunLog | None:
    """The run's Foxglove channels (a file in ``out``, a live server), or None for neither."""
    mcap = None if out is None or not settings.log.mcap else _fresh(out / "run.mcap")
    runlog = None if mcap is None and not live else RunLog(
        settings.log, settings.camera, (scenario.length, scenario.width), mcap, live=live,
        ball_diameter_m=settings.detector.ball_diameter_m, live_host=live_host,
        run=run_record(settings, "sim", scenario.name))
    if runlog is not None and runlog.port is not None:
        print(f"live view: ws://{live_host}:{runlog.port} (Foxglove: Open connection, "
              "Foxglove WebSocket)", flush=True)
    return runlog


class SimPerceive:
    """The runner's perceive step in the embedded world.

    A rendered frame through the real detector, or the perception model; a frame that does
    not come leaves the last one.
    """

    def __init__(self, settings: Settings, robot: SimulatedRobot, runlog: RunLog | None,
                 timing: Timing) -> None:
        self.robot, self.runlog, self.timing = robot, runlog, timing
        self.detector = Detector(settings.detector, settings.camera) \
            if settings.sim.perception == "render" else None
        self.ready = 0.0  # when this tick's frame (or model observation) became available
        self.last: Observation | None = None

    def __call__(self) -> Observation | None:
        """This tick's Observation, stamped with its arrival in simulated time."""
        robot = self.robot
        if self.detector is None:
            obs = robot.observation()
            self.ready = time.perf_counter()
            if obs is not None:
                self.last = dataclasses.replace(obs, received=robot.world.time)
            return self.last
        t0 = time.perf_counter()
        frame = robot.frame()
        self.ready = time.perf_counter()
        if frame is not None:
            if self.runlog is not None:
                self.runlog.frame(frame.stamp, frame)
            self.last = dataclasses.replace(self.detector.detect(frame),
                                            received=robot.world.time)
            self.timing.render.append(self.ready - t0)
            self.timing.detect.append(time.perf_counter() - self.ready)
        return self.last


def _ending(robot: SimulatedRobot, runner: Runner, status: str) -> str | None:
    """Why the run ends now (the world's verdict, the tree's end), or None to go on."""
    reason = robot.finished()
    if reason is None and status == "SUCCESS":
        world = robot.world
        reason = (f"released {world.count('blue', 'delivered')} of {world.blue_total} blue "
                  "balls into the basket")
    elif reason is None and status == "FAILURE":
        reason = f"mission failed at {' > '.join(runner.running_path())}"
    return reason


def once_a_second(trace: list[TickTrace]) -> list[TickTrace]:
    """The first tick of each second of the run, by the clock (whatever the tick rate)."""
    out: list[TickTrace] = []
    for tick in trace:
        if not out or tick.t >= out[-1].t + 1.0 - 1e-9:
            out.append(tick)
    return out


def _write_outputs(out: Path, result: SimResult, scenario: Scenario,
                   believed: list[tuple[float, float]],
                   stalls: list[tuple[float, float]]) -> None:
    """summary.json, tree.json and trajectory.png in ``out``."""
    summary, runner = result.summary, result.runner
    reason = summary["reason"]
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    (out / "tree.json").write_text(json.dumps(runner.snapshot(), indent=1) + "\n")
    plan = runner.watch.get(PLAN)
    start = Pose2(*scenario.start)
    planned = [start.apply(p) for p in plan.targets] if plan else []
    mode = plan.mode if plan else "no plan"
    title = (f"{scenario.name}: {'SUCCESS' if summary['success'] else 'FAILED'} in "
             f"{summary['time_s']:.1f} s ({mode} plan) - {reason}")
    failure = result.failure
    why = None if failure is None or failure.true_at is None else (failure.true_at,
                                                                    failure.believed_at)
    ellipses = [(t.believed[:2], t.cov) for t in once_a_second(result.trace)
                if t.believed is not None and t.cov is not None]
    last = result.trace[-1].model if result.trace else ()
    model = [(b.colour, b.xy, b.cov) for b in last if b.state != "in"]
    draw_trajectory(result.robot.world, planned, title, out / "trajectory.png", believed,
                    stalls, why, ellipses, model)


Link = Literal["tcp", "local"]
"""How the controller reaches the simulated myRIO: the real client over loopback TCP, or the
in-process mailbox (transport/local.py) that benches use; both carry the same frames."""


@contextlib.contextmanager
def sim_link(settings: Settings, scenario: Scenario, link: Link = "tcp"
             ) -> Iterator[tuple[SimulatedRobot, MyRioClient | LocalLink]]:
    """The simulated robot and the controller's myRIO link, connected; closed after.

    ``tcp``: the real client over loopback, as on the robot; ``local``: the same frames
    through an in-process mailbox, with no socket and no sender thread.
    """
    local = LocalLink(settings.myrio.frame) if link == "local" else None
    robot = SimulatedRobot(scenario, settings.sim, settings.camera, settings.myrio.frame,
                           Gates.of(settings.detector),
                           frames=local.take if local is not None else None)
    client: MyRioClient | LocalLink
    if local is not None:
        client = local.start()
    else:
        client = MyRioClient(dataclasses.replace(settings.myrio, host="127.0.0.1",
                                                 port=robot.port)).start()
    try:
        if not client.wait_connected(10.0):  # pragma: no cover - loopback always answers
            raise RuntimeError("the simulated myRIO did not accept the connection")
        robot.connected()
        yield robot, client
    finally:
        client.close()
        robot.close()


def simulate(settings: Settings, scenario: Scenario, out: Path | None = None,
             live: bool = False, real_time: bool = False,
             live_host: str = "127.0.0.1", link: Link = "tcp") -> SimResult:
    """Runs one mission in the embedded world, and writes or serves its logs.

    With ``out``, summary.json, ticks.jsonl, tree.json, trajectory.png and run.mcap go
    there; with ``live``, the run.mcap channels are served on ``live_host`` (loopback by
    default; port ``log.live_port``) for Foxglove; ``real_time`` paces simulated time to
    the wall clock, so a person can watch. ``link``: see :data:`Link` (benches: local).
    """
    timing = Timing()
    started = time.perf_counter()
    runlog = _open_runlog(settings, scenario, out, live, live_host)  # a port in use: first
    try:
        with sim_link(settings, scenario, link) as (robot, client):
            stalls: list[tuple[float, float]] = []  # where the progress guard saw legs stall
            trace: list[TickTrace] = []
            bounds: dict[str, float] = {}
            runner, reason, believed, stages = _run(settings, scenario, robot, client, runlog,
                                                    timing, out, real_time, stalls, trace,
                                                    bounds)
    finally:
        if runlog is not None:
            runlog.close()
    timing.wall_s = time.perf_counter() - started
    summary = robot.summary(settings.planner.mode, runner.ticks, reason)
    failure = None if summary["success"] else post_mortem(
        robot.world, trace, runner.root.status.name, stages, settings.sim.time_limit_s)
    if failure is not None:  # why it failed, not how it ended
        summary["reason"] = failure.line()
    summary["failure"] = None if failure is None else failure.as_json()
    summary["pose"] = pose_honesty(trace)
    summary["balls"] = ball_honesty(trace, [b.color for b in scenario.balls])
    summary["believed_held"] = trace[-1].held if trace else 0
    p = settings.behaviours
    learned = runner.watch.get(CONTACTS)
    top = p.track.push_speed * p.drive.forward_full_mps * runner.watch.get(DRIVE_GAINS)[0]
    summary["contacts"] = contact_honesty(learned, robot.world,
                                          push_speed_mps(learned, p.intake.want, top),
                                          p.track.push_past_m)
    result = SimResult(summary, runner, robot, timing, stages, bounds, trace, failure)
    if out is not None:
        _write_outputs(out, result, scenario, believed, stalls)
    return result


def _run(settings: Settings, scenario: Scenario, robot: SimulatedRobot,
         client: MyRioClient | LocalLink,
         runlog: RunLog | None, timing: Timing, out: Path | None, real_time: bool,
         stalls: list[tuple[float, float]], trace: list[TickTrace], bounds: dict[str, float]
         ) -> tuple[Runner, str, list[tuple[float, float]], dict[str, float]]:
    """The mission's tick loop in lock-step with the world.

    It gives the runner, how the run ended, the believed poses and the seconds per stage;
    ``trace`` gets what the controller did and believed each tick, for the post-mortem, and
    ``bounds`` each stage's bound's share (its true motion at the fastest pace).
    """
    faults = robot.world.faults
    fastest = envelope(scenario, settings.sim, faults.gains if faults is not None else (1, 1, 1))
    perceive = SimPerceive(settings, robot, runlog, timing)

    def send(cmd: MotionCommand) -> None:
        client.send(cmd)
        timing.frame_to_command.append(time.perf_counter() - perceive.ready)
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    log = open(out / "ticks.jsonl", "w") if out is not None else None  # noqa: SIM115
    runner = Runner(create_mission_tree(settings), clock=lambda: robot.world.time,
                    perceive=perceive, send=send, link_healthy=lambda: client.healthy,
                    log=log, tick_times=timing.tree, filters=command_filters(settings),
                    records=log is not None or runlog is not None)
    believed: list[tuple[float, float]] = []  # the controller's own pose, for the picture
    pace = time.perf_counter()
    greens = [ArenaBall("green", x, y) for x, y in scenario.green]
    stages: dict[str, float] = {}
    try:
        while True:
            status = runner.tick()
            pose = runner.watch.get(POSE)
            if pose is not None:
                believed.append((pose[0], pose[1]))
            leaf = runner.running_nodes()[-1]
            stage = stage_of(leaf)
            trace.append(TickTrace(  # references, no copies: a trace of every tick is cheap
                robot.world.time, leaf.name, leaf.feedback_message, stage, pose,
                robot.world.path[-1], runner.watch.get(RED_MEMORY), runner.last_filtered,
                len(runner.watch.get(HELD)) + runner.watch.get(DELIVERED),
                robot.world.ball_places(),
                robot.world.balls_on_floor(), runner.watch.get(POSE_COV),
                runner.watch.get(BALLS)))
            stalls.extend(p for p in runner.watch.get(ROUTE).keep_out if p not in stalls)
            if runlog is not None:
                balls = [*greens, *(ArenaBall(b.color, b.x, b.y, b.state)
                                    for b in robot.world.balls)]
                runlog.tick(tick_view(runner, balls, robot.world.pose))
            if real_time:  # a person is watching: simulated seconds take wall seconds
                time.sleep(max(0.0, pace + robot.world.time - time.perf_counter()))
            reason = _ending(robot, runner, status.name)
            if reason is not None:
                return runner, reason, believed, stages
            before, was = robot.world.time, robot.world.path[-1][1:]
            robot.advance()  # this tick's command runs until the next tick: its stage's time
            stages[stage] = stages.get(stage, 0.0) + robot.world.time - before
            bounds[stage] = bounds.get(stage, 0.0) + kinematic_s(was, robot.world.path[-1][1:],
                                                                 fastest)
    finally:
        if log is not None:
            log.close()
