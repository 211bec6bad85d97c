"""BackOff alone (behaviours/back_off.py): away from a ball too near to see."""

from __future__ import annotations

import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.transport.codec import STOP
from tests.behaviour_harness import Board


def test_back_off_steps_away_from_a_ball_too_near_to_be_seen(b):
    """Stage 2's ball is believed half a metre ahead, under the camera's view: BackOff
    reverses straight away from it until it is back_within_m away, then hands over."""
    from corral.behaviours.back_off import BackOff
    board = Board(drive=b.drive)
    board.plan(targets=((2.0, 0.0), (3.0, 1.0), (3.0, -1.0)))
    board.set(K.POSE, (2.95, 1.0, 0.0))  # the ball at (3.45, 1.0): 0.5 m straight ahead
    back = BackOff(1, b.search, (0.45, 0.0, 0.0))
    status, cmd = board.tick(back)
    assert status == Status.RUNNING and cmd.forward == pytest.approx(-b.search.back_speed)
    assert cmd.left == pytest.approx(0.0)
    while status == Status.RUNNING:
        status, cmd = board.tick(back)
    assert status == Status.FAILURE and cmd == STOP
    assert 3.45 - board.get(K.POSE)[0] == pytest.approx(b.search.back_within_m, abs=0.02)


def test_back_off_gives_up_when_the_robot_does_not_get_away(b, board):
    """A wall behind (the pose does not move): after back_max_s the search takes over."""
    from corral.behaviours.back_off import BackOff
    board.plan(targets=((2.0, 0.0), (3.0, 1.0), (3.0, -1.0)))
    board.set(K.POSE, (2.95, 1.0, 0.0))
    back = BackOff(1, b.search, (0.45, 0.0, 0.0))
    ticks = 0
    while board.tick(back)[0] == Status.RUNNING:
        ticks += 1
    assert ticks * board.dt == pytest.approx(b.search.back_max_s, abs=2 * board.dt)
