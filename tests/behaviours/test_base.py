"""What every mission behaviour shares (behaviours/base.py): the keys it may touch, the clock,
the one command, and the lagging odometry."""

from __future__ import annotations

import dataclasses
import math

import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.base import Condition, MissionBehaviour, clamp
from corral.behaviours.drive import Odometry
from corral.transport.codec import MotionCommand


class _Drives(MissionBehaviour):
    """An action that reads the pose and drives ahead at the clock's value."""

    reads = (K.POSE,)

    def update(self) -> Status:
        self.drive(forward=min(1.0, self.now))
        return Status.RUNNING


class _Looks(Condition):
    """A condition that tries to command: it must not be able to."""

    def update(self) -> Status:
        self.drive(forward=0.5)
        return Status.SUCCESS


def test_an_action_registers_the_clock_the_observation_its_reads_and_the_command(board):
    action = _Drives("drives")
    assert action.bb.read == {K.CLOCK, K.OBSERVATION, K.POSE}  # exactly these, no more
    assert action.bb.write == {K.COMMAND}


def test_an_action_reads_the_clock_from_the_blackboard_and_writes_the_command(board):
    board.now = 0.25
    status, cmd = board.tick(_Drives("drives"))
    assert status == Status.RUNNING and cmd == MotionCommand(forward=0.25)


def test_a_condition_cannot_write_the_command(board):
    looks = _Looks("looks?")
    assert looks.bb.write == set()
    with pytest.raises(AttributeError):  # py_trees refuses a key the client did not register
        board.tick(looks)
    assert board.get(K.COMMAND) is None


def test_odometry_follows_a_command_with_the_wheels_lag(b):
    drive = dataclasses.replace(b.drive, response_time_s=0.2, latency_s=0.0)
    odo = Odometry(drive, now=0.0)
    cmd = MotionCommand(forward=1.0)  # sent at 0.0, on the wire since
    first = odo(0.1, cmd)[0]  # the speed c(1 - e^(-t/0.2)) integrated over the first 0.1 s
    tau = 0.2
    assert first == pytest.approx(drive.forward_full_mps * (0.1 - tau * (1 - math.exp(-0.1 / tau))))
    for k in range(2, 40):
        step = odo(0.1 * k, cmd)[0]
    assert step == pytest.approx(drive.forward_full_mps * 0.1, rel=1e-6)  # caught up
    after = odo(0.1 * 40, MotionCommand())[0]  # STOP sent at 3.9 s
    assert 0.0 < after < step  # still moving on after its command stopped


def test_odometry_without_lag_moves_at_once_and_its_gains_scale_each_axis(b):
    drive = dataclasses.replace(b.drive, response_time_s=0.0, latency_s=0.0)
    odo = Odometry(drive, now=0.0)
    moved = odo(0.5, MotionCommand(forward=0.4, left=-0.2, turn=0.1), gains=(1.1, 0.9, 1.2))
    assert moved == pytest.approx(drive.motion(0.4, -0.2, 0.1, 0.5, (1.1, 0.9, 1.2)))


def test_clamp_limits_both_ways():
    assert (clamp(2.0, 1.5), clamp(-2.0, 1.5), clamp(0.3, 1.5)) == (1.5, -1.5, 0.3)


# -- Odometry against the simulator's own drive (tests/sim_wheels.py), and alone ---------

def _commands():
    """Half a second each: forward, a small turn, sideways under the dead band, STOP,
    a turn and sideways at once, back, STOP."""
    legs = [MotionCommand(forward=0.6), MotionCommand(turn=0.3), MotionCommand(left=0.02),
            MotionCommand(), MotionCommand(left=-0.5, turn=-0.4), MotionCommand(forward=-0.3),
            MotionCommand()]
    return [leg for leg in legs for _ in range(15)]


def _follow(settings, b, response_s, latency_s, dead_band):
    """Each tick's travel (forward, left, turn) of the simulator's robot and of Odometry
    told the same drive, the runner's way: each tick the command sent the tick before."""
    from tests.sim_wheels import sim_wheels
    world = sim_wheels(settings, response_s=response_s, latency_s=latency_s, dead_band=dead_band)
    drive = dataclasses.replace(b.drive, response_time_s=response_s, latency_s=latency_s,
                                dead_band=dead_band)
    odo, dt, rows = Odometry(drive, now=0.0), 1 / 30, []
    for k, cmd in enumerate(_commands()):
        before = list(world.pose)
        world.step(cmd, dt)  # the tick's command acts until the next tick
        model = odo((k + 1) * dt, cmd)  # ... where the model hears of it as sent
        c, s = math.cos(before[2]), math.sin(before[2])
        dx, dy = world.pose[0] - before[0], world.pose[1] - before[1]
        rows.append((model, (c * dx + s * dy, -s * dx + c * dy, world.pose[2] - before[2])))
    return odo, world, rows


@pytest.mark.parametrize(("response_s", "latency_s"), [(0.0, 0.0), (0.15, 0.03), (0.35, 0.10)])
def test_odometry_follows_the_simulator_s_drive_through_latency_dead_band_and_response(
        settings, b, response_s, latency_s):
    """The model's travel, summed, stays with the world's robot (within the half a tick by
    which the world's stepped response leads the integrated one)."""
    _, _, rows = _follow(settings, b, response_s, latency_s, dead_band=0.05)
    total_model = [sum(r[0][i] for r in rows) for i in range(3)]
    total_world = [sum(r[1][i] for r in rows) for i in range(3)]
    assert total_model[:2] == pytest.approx(total_world[:2], abs=0.01)
    assert total_model[2] == pytest.approx(total_world[2], abs=math.radians(1.0))
    running = [0.0, 0.0]
    for model, world in rows:  # tick by tick, the model never strays far
        running = [running[0] + model[0] - world[0], running[1] + model[1] - world[1]]
        assert math.hypot(*running) < 0.02


def test_odometry_s_latency_queue_holds_a_command_as_long_as_the_simulator_does(settings, b):
    """0.1 s of latency: neither the world's robot nor the model moves for the three ticks
    after the first motion was sent; both move from the same tick on."""
    _, _, rows = _follow(settings, b, 0.15, 0.10, dead_band=0.0)
    first_model = next(k for k, (m, _) in enumerate(rows) if abs(m[0]) > 1e-9)
    first_world = next(k for k, (_, w) in enumerate(rows) if abs(w[0]) > 1e-9)
    assert first_model == first_world == 3  # sent at tick 0, acting from 0.1 s on


def test_odometry_s_dead_band_moves_neither_the_model_nor_the_world(settings, b):
    """A sideways command of 0.02 under a dead band of 0.05: no sideways travel for
    either; over the band, both move."""
    _, _, rows = _follow(settings, b, 0.0, 0.0, dead_band=0.05)
    creeping = rows[31:45]  # the sideways leg, after the turn has stopped at once
    assert all(abs(m[1]) < 1e-12 and abs(w[1]) < 1e-12 for m, w in creeping)
    _, _, moving = _follow(settings, b, 0.0, 0.0, dead_band=0.01)
    assert all(abs(m[1]) > 1e-4 and abs(w[1]) > 1e-4 for m, w in moving[31:45])


@pytest.mark.parametrize(("response_s", "latency_s", "loop_ticks"),
                         [(0.15, 0.03, 0), (0.35, 0.10, 0), (0.15, 0.03, 2)])
def test_odometry_s_coast_is_where_the_simulator_s_robot_comes_to_rest(
        settings, b, response_s, latency_s, loop_ticks):
    """Forward then turning at speed, told to stop: the coast the model predicts is the
    world's to a centimetre and a degree. With a loop delay, the command on the wire goes
    on that long before STOP is sent."""
    from tests.sim_wheels import sim_wheels
    dt = 1 / 30
    world = sim_wheels(settings, response_s=response_s, latency_s=latency_s)
    drive = dataclasses.replace(b.drive, response_time_s=response_s, latency_s=latency_s,
                                loop_delay_s=loop_ticks * dt)
    odo, cmd = Odometry(drive, now=0.0), MotionCommand(forward=0.8, turn=0.5)
    odo(0.0, MotionCommand())
    for k in range(1, 46):
        world.step(cmd, dt)
        odo(k * dt, cmd)
    coast = odo.coast()
    start = list(world.pose)
    for _ in range(loop_ticks):  # the loop's delay: the command goes on
        world.step(cmd, dt)
    for _ in range(120):  # four seconds of STOP: at rest
        world.step(MotionCommand(), dt)
    c, s = math.cos(start[2]), math.sin(start[2])
    ex, ey = world.pose[0] - start[0], world.pose[1] - start[1]
    assert world.vel == pytest.approx([0.0, 0.0, 0.0], abs=1e-4)
    assert math.hypot(coast[0] - (c * ex + s * ey), coast[1] - (-s * ex + c * ey)) < 0.01
    assert coast[2] == pytest.approx(world.pose[2] - start[2], abs=math.radians(1.0))


@pytest.mark.parametrize("response_s", [0.0, 0.15, 0.35])
def test_odometry_s_sensitivity_to_the_response_matches_finite_differences(b, response_s):
    """``per_response`` against two odometries a hair apart in response time, on a
    command sequence with latency and a dead band; at 0 too (one-sided): the response
    can be learned from a robot calibrated at 0."""
    drive = dataclasses.replace(b.drive, response_time_s=response_s, latency_s=0.05,
                                dead_band=0.05)
    eps = 1e-6
    odo, shifted, dt, sent = Odometry(drive, now=0.0), Odometry(drive, now=0.0), 1 / 30, None
    sent = MotionCommand()
    nonzero = 0
    for k, cmd in enumerate(_commands(), start=1):
        base = odo(k * dt, sent, response_s=response_s)
        more = shifted(k * dt, sent, response_s=response_s + eps)
        numeric = [(m - a) / eps for a, m in zip(base, more, strict=True)]
        assert odo.per_response == pytest.approx(numeric, rel=1e-3, abs=1e-5)
        nonzero += any(abs(v) > 1e-3 for v in odo.per_response)
        sent = cmd
    assert nonzero > 5  # the command changes teach the response at every response time
