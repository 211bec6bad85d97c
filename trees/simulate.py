"""``corral sim``: the mission tree in the embedded world, exactly as on the robot.

``corral sim``: the mission tree in the embedded world, through a frame source and the
real myRIO client on loopback, exactly as on the robot.
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path
from typing import Any

from behaviours.blackboard import PLAN, POSE
from perception.detector import Detector
from perception.geometry import from_frame
from perception.observation import Observation
from sim.camera import Gates
from sim.robot import SimulatedRobot
from sim.scenario import Scenario
from sim.trajectory import draw_trajectory
from transport.client import MyRioClient
from transport.codec import MotionCommand
from trees.mission import command_filters, create_mission_tree
from trees.runlog import ArenaBall, RunLog, tick_view
from trees.runner import Runner
from trees.settings import Settings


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


def _fresh(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def simulate(st: Settings, scenario: Scenario, out: Path | None = None, live: bool = False,
             real_time: bool = False) -> SimResult:
    """Runs one mission in the embedded world, and writes or serves its logs.

    Run one mission; with ``out``, write summary.json, ticks.jsonl, tree.json,
    trajectory.png and run.mcap there; with ``live``, serve the run.mcap channels on
    127.0.0.1 (``log.live_port``) for Foxglove; ``real_time`` paces simulated time to the
    wall clock, so a person can watch.
    """
    timing = Timing()
    started = time.perf_counter()
    # the log first: a live-view port in use is one line before the world starts
    mcap = None if out is None or not st.log.mcap else _fresh(out / "run.mcap")
    runlog = None if mcap is None and not live else RunLog(
        st.log, st.camera, (scenario.length, scenario.width), mcap, live=live,
        ball_diameter_m=st.detector.ball_diameter_m)
    if runlog is not None and runlog.port is not None:
        print(f"live view: ws://127.0.0.1:{runlog.port} (Foxglove: Open connection, "
              "Foxglove WebSocket)", flush=True)
    d = st.detector
    robot = SimulatedRobot(scenario, st.sim, st.camera, st.myrio.frame,
                           Gates.of(d))
    link = dataclasses.replace(st.myrio, host="127.0.0.1", port=robot.port)
    client = MyRioClient(link).start()
    if not client.wait_connected(10.0):  # pragma: no cover - loopback always answers
        raise RuntimeError("the simulated myRIO did not accept the connection")
    robot.connected()
    ready = [0.0]  # when this tick's frame (or model observation) became available
    last: list[Observation | None] = [None]  # a frame that does not come leaves the last one
    if st.sim.perception == "render":
        detector = Detector(d, st.camera)

        def perceive() -> Observation | None:
            t0 = time.perf_counter()
            frame = robot.frame()
            ready[0] = time.perf_counter()
            if frame is not None:
                if runlog is not None:
                    runlog.frame(frame.stamp, frame)
                last[0] = dataclasses.replace(detector.detect(frame), received=robot.world.time)
                timing.render.append(ready[0] - t0)
                timing.detect.append(time.perf_counter() - ready[0])
            return last[0]
    else:
        def perceive() -> Observation | None:
            obs = robot.observation()
            ready[0] = time.perf_counter()
            if obs is not None:
                last[0] = dataclasses.replace(obs, received=robot.world.time)
            return last[0]

    def send(cmd: MotionCommand) -> None:
        client.send(cmd)
        timing.frame_to_command.append(time.perf_counter() - ready[0])
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
    log = open(out / "ticks.jsonl", "w") if out is not None else None  # noqa: SIM115
    runner = Runner(create_mission_tree(st), clock=lambda: robot.world.time, perceive=perceive,
                    send=send, link_healthy=lambda: client.healthy, log=log,
                    tick_times=timing.tree, filters=command_filters(st))
    believed: list[tuple[float, float]] = []  # the controller's own pose, for the picture
    pace = time.perf_counter()
    greens = [ArenaBall("green", x, y) for x, y in scenario.green]
    try:
        while True:
            status = runner.tick()
            pose = runner.watch.get(POSE)
            if pose is not None:
                believed.append((pose[0], pose[1]))
            if runlog is not None:
                w = robot.world
                runlog.tick(tick_view(runner, [*greens, *(ArenaBall(b.color, b.x, b.y, b.state)
                                                          for b in w.balls)], w.pose))
            if real_time:  # a person is watching: simulated seconds take wall seconds
                time.sleep(max(0.0, pace + robot.world.time - time.perf_counter()))
            reason = robot.finished()
            if reason is None and status.name == "SUCCESS":
                w = robot.world
                reason = (f"released {w.count('blue', 'delivered')} of {w.blue_total} blue "
                          "balls into the basket")
            elif reason is None and status.name == "FAILURE":
                reason = f"mission failed at {' > '.join(runner.running_path())}"
            if reason is not None:
                break
            robot.advance()
    finally:
        client.close()
        robot.close()
        if log is not None:
            log.close()
        if runlog is not None:
            runlog.close()
    timing.wall_s = time.perf_counter() - started
    summary = robot.summary(st.planner.mode, runner.ticks, reason)
    if out is not None:
        (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
        (out / "tree.json").write_text(json.dumps(runner.snapshot(), indent=1) + "\n")
        plan = runner.watch.get(PLAN)
        sx, sy, syaw = scenario.start
        planned = [from_frame(p, (sx, sy), syaw) for p in plan.targets] if plan else []
        mode = plan.mode if plan else "no plan"
        title = (f"{scenario.name}: {'SUCCESS' if summary['success'] else 'FAILED'} in "
                 f"{summary['time_s']:.1f} s ({mode} plan) - {reason}")
        draw_trajectory(robot.world, planned, title, out / "trajectory.png", believed)
    return SimResult(summary, runner, robot, timing)
