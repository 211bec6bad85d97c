"""BallDone alone (behaviours/ball_done.py): which planned stages are left."""

from __future__ import annotations

from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.ball_done import BallDone


def test_ball_done_counts_balls_on_the_way_and_skipped(board):
    board.plan(order=(0, 2), collected_by=(1, 3))  # ball 1 is taken on the way to stop 2
    first, second, third = BallDone(0), BallDone(1), BallDone(2)
    assert board.tick(first)[0] == Status.FAILURE
    board.set(K.COLLECTED, 1)
    assert board.tick(first)[0] == Status.SUCCESS and board.tick(second)[0] == Status.FAILURE
    board.set(K.COLLECTED, 2)
    assert board.tick(second)[0] == Status.FAILURE  # its stop has two balls to take
    board.set(K.SKIPPED, 1)
    assert board.tick(second)[0] == Status.SUCCESS
    assert board.tick(third)[0] == Status.SUCCESS  # the plan has only two stages
