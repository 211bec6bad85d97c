"""SearchBlue and SearchGoal alone (behaviours/search.py)."""

from __future__ import annotations

import math

import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.search import SearchBlue, SearchGoal


def test_search_blue_turns_toward_the_believed_ball_then_gives_up(b, board):
    """The plan's angle says left, but the pose puts the surveyed ball on the right."""
    board.plan(targets=((2.0, 0.0), (3.0, -1.0), (3.0, 1.0)), angles=(0.0, 0.8, 0.0, 0.0))
    search = SearchBlue(1, b.search, b.drive, start=(0.45, 0.0, 0.0))
    status, cmd = board.tick(search)
    assert status == Status.RUNNING and cmd.turn == -b.search.turn_speed  # clockwise
    while status == Status.RUNNING:
        status, cmd = board.tick(search)
    assert status == Status.SUCCESS and board.get(K.SKIPPED) == 1
    assert board.get(K.HEADING_CORRECTION) == pytest.approx(math.radians(b.search.give_up_deg),
                                                           abs=0.05)


def test_search_goal_slows_down_after_270_degrees(b, board):
    board.plan()
    search = SearchGoal(b.search, b.drive)
    speeds = []
    status = Status.RUNNING
    while status == Status.RUNNING:
        status, cmd = board.tick(search)
        speeds.append(abs(cmd.turn))
    assert status == Status.FAILURE
    slow_from = speeds.index(b.search.slow_speed)
    turned = slow_from * b.drive.turn_rate(b.search.turn_speed) * board.dt
    assert math.degrees(turned) == pytest.approx(b.search.slow_after_deg, abs=2.0)
