"""What every mission behaviour shares (behaviours/base.py): the keys it may touch, the clock,
the one command, and the lagging odometry."""

from __future__ import annotations

import dataclasses

import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.base import Condition, MissionBehaviour, Odometry, clamp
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
    cmd = MotionCommand(forward=1.0)
    first = odo(0.1, cmd)[0]  # the wheels have reached 1 - e^-0.5 of the speed
    assert first == pytest.approx(drive.forward_full_mps * 0.1 * (1 - 2.718281828 ** -0.5))
    for k in range(2, 40):
        step = odo(0.1 * k, cmd)[0]
    assert step == pytest.approx(drive.forward_full_mps * 0.1, rel=1e-6)  # caught up
    after = odo(0.1 * 40 + 0.1, MotionCommand())[0]
    assert 0.0 < after < step  # still moving on after its command stopped


def test_odometry_without_lag_moves_at_once_and_its_gains_scale_each_axis(b):
    drive = dataclasses.replace(b.drive, response_time_s=0.0, latency_s=0.0)
    odo = Odometry(drive, now=0.0)
    moved = odo(0.5, MotionCommand(forward=0.4, left=-0.2, turn=0.1), gains=(1.1, 0.9, 1.2))
    assert moved == pytest.approx(drive.motion(0.4, -0.2, 0.1, 0.5, (1.1, 0.9, 1.2)))


def test_clamp_limits_both_ways():
    assert (clamp(2.0, 1.5), clamp(-2.0, 1.5), clamp(0.3, 1.5)) == (1.5, -1.5, 0.3)
