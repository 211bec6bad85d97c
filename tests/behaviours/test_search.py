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


def _turn_ticks(b, board):
    """Ticks of one whole SearchGoal turn (to give_up_deg at its two speeds), and some."""
    fast = math.radians(b.search.slow_after_deg) / b.drive.turn_rate(b.search.turn_speed)
    slow = math.radians(b.search.give_up_deg - b.search.slow_after_deg) / \
        b.drive.turn_rate(b.search.slow_speed)
    return int((fast + slow) / board.dt) + 5


def test_search_goal_slows_down_after_270_degrees(b, board):
    board.plan()
    search = SearchGoal(b.search, b.drive)
    speeds = []
    for _ in range(_turn_ticks(b, board)):
        status, cmd = board.tick(search)
        assert status == Status.RUNNING  # never FAILURE: the mission must go on
        speeds.append(abs(cmd.turn))
    slow_from = speeds.index(b.search.slow_speed)
    turned = slow_from * b.drive.turn_rate(b.search.turn_speed) * board.dt
    assert math.degrees(turned) == pytest.approx(b.search.slow_after_deg, abs=2.0)


def test_search_goal_that_finds_nothing_moves_to_look_from_in_front_of_the_basket(b, board):
    """A full turn with no green ball: it drives toward the first vantage point (by the pose),
    facing the basket, and once there turns again."""
    board.plan()
    basket = (b.arena.green_x_m, 0.0)
    search = SearchGoal(b.search, b.drive, basket=basket)
    board.set(K.POSE, (0.6, 0.9, 0.0))  # near the basket, facing away from it
    for _ in range(_turn_ticks(b, board)):
        status, cmd = board.tick(search)
    vantage = (basket[0] + b.search.vantage_m[0], 0.0)
    status, cmd = board.tick(search)
    assert status == Status.RUNNING and search.vantage == vantage
    assert cmd.forward > 0 and cmd.left < 0  # ahead (+x) and to the right (-y), body frame
    board.set(K.POSE, (vantage[0], vantage[1] + 0.05, math.pi))  # there, facing the basket
    status, cmd = board.tick(search)
    assert status == Status.RUNNING and search.vantage is None and cmd.turn != 0.0
    assert cmd.forward == cmd.left == 0.0
