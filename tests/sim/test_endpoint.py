"""The simulated myRIO (sim/endpoint.py, sim/robot.py): driving over TCP, the last command held,
the watchdog."""

from __future__ import annotations

import dataclasses
import math

import pytest

from corral.sim.camera import Gates
from corral.sim.robot import SimulatedRobot
from corral.sim.scenario import generate
from corral.transport.client import MyRioClient
from corral.transport.codec import MotionCommand
from tests.conftest import link_to
from tests.mission_harness import simulated_robot


def test_scripted_drive_over_tcp_moves_the_robot_as_commanded(settings):
    robot = simulated_robot(settings)
    s = settings.sim
    with MyRioClient(link_to(settings, robot.port)) as client:
        robot.connected()
        for _ in range(60):  # 2 s forward at half scale
            client.send(MotionCommand(forward=0.5))
            robot.advance()
        x_after = robot.world.pose[0]
        for _ in range(30):  # 1 s turning left at half scale
            client.send(MotionCommand(turn=0.5))
            robot.advance()
    tau, v, t = s.response_time_s, 0.5 * s.forward_full_mps, 2.0
    expected = v * (t - tau * (1 - math.exp(-t / tau)))
    assert x_after - 1.0 == pytest.approx(expected, rel=0.03)
    assert robot.world.pose[2] > math.radians(0.5 * s.turn_full_deg_s) * 0.8
    assert robot.endpoint.frames == 90 and robot.endpoint.missed == 0
    robot.close()


def test_lateral_command_moves_left(settings):
    robot = simulated_robot(settings)
    with MyRioClient(link_to(settings, robot.port)) as client:
        robot.connected()
        for _ in range(30):
            client.send(MotionCommand(left=0.5))
            robot.advance()
    assert robot.world.pose[1] > 0.15 and abs(robot.world.pose[0] - 1.0) < 1e-9
    robot.close()


def test_the_last_command_holds_until_the_next_frame(settings):
    quick = dataclasses.replace(settings.sim, command_timeout_s=0.05, world="ideal")
    sc = generate(1)
    robot = SimulatedRobot(sc, quick, settings.camera, settings.myrio.frame,
                           Gates.of(settings.detector))
    with MyRioClient(link_to(settings, robot.port)) as client:
        robot.connected()
        client.send(MotionCommand(forward=0.5))
        robot.advance()
        moved = robot.world.pose[0]
        robot.advance()  # no frame this time: the forward command holds
    assert robot.world.command == MotionCommand(forward=0.5) and robot.endpoint.missed == 1
    assert robot.world.pose[0] > moved
    robot.close()


def test_the_simulated_myrio_watchdog_stops_the_wheels_when_the_pc_dies(settings):
    """The PC dies mid-drive (frames just stop, no closing STOP): the last command holds only
    until the watchdog (0.25 s of no frame), then the wheels are stopped, within 0.3 s of
    the last frame."""
    import socket

    from corral.transport.codec import STOP, encode
    robot = simulated_robot(settings)
    fmap = settings.myrio.frame
    pc = socket.create_connection(("127.0.0.1", robot.port), timeout=10)
    pc.sendall(encode(STOP, fmap))  # every connection opens with STOP
    robot.connected()
    for _ in range(30):  # a second at full speed ahead
        pc.sendall(encode(MotionCommand(forward=1.0), fmap))
        robot.advance()
    last_frame = robot.world.time - robot.dt  # the step that took the last frame began here
    pc.close()  # the PC dies
    stopped_at = None
    for _ in range(20):
        robot.advance()
        if stopped_at is None and robot.world.command == STOP:
            stopped_at = robot.world.time - robot.dt
    assert settings.sim.myrio_watchdog_s == 0.25
    assert stopped_at is not None and stopped_at - last_frame <= 0.3
    assert stopped_at - last_frame >= 0.25 - 1e-9  # it held the last command until then
    assert robot.world.vel[0] < 0.2 * settings.sim.forward_full_mps  # the wheels run down
    robot.close()


def test_an_in_process_myrio_takes_the_same_frames_as_over_tcp_and_holds_the_last(settings):
    """The bench's link (transport/local.py): the same commands drive the world to the same
    pose as over TCP, and a step with no frame holds the last command, as over TCP."""
    from corral.transport.local import LocalLink

    script = [MotionCommand(forward=0.5)] * 20 + [MotionCommand(left=-0.3, turn=0.4)] * 15
    tcp = simulated_robot(settings, world="realistic")
    with MyRioClient(link_to(settings, tcp.port)) as client:
        tcp.connected()
        for cmd in script:
            client.send(cmd)
            tcp.advance()
    tcp.close()
    link = LocalLink(settings.myrio.frame)
    sc = tcp.scenario
    local = SimulatedRobot(sc, tcp.sim, settings.camera, settings.myrio.frame,
                           Gates.of(settings.detector), frames=link.take)
    link.start()
    local.connected()
    for cmd in script:
        link.send(cmd)
        local.advance()
    assert local.world.pose == tcp.world.pose and local.endpoint.frames == len(script)
    local.advance()  # no frame came: the last command holds
    assert local.world.command == tcp.world.command and local.endpoint.missed == 1
    with pytest.raises(RuntimeError, match="listens on no port"):
        _ = local.port
