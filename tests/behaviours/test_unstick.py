"""Unstick alone (behaviours/unstick.py): no approach waits for ever."""

from __future__ import annotations

import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.transport.codec import MotionCommand
from tests.behaviour_harness import Board


def _unstick(b, index):
    from corral.behaviours.unstick import Unstick
    return Unstick(b.progress, tag="1", index=index, drive=b.drive, arena=b.arena,
                   clear_m=b.avoid.keep_off_m)


def test_unstick_waits_while_the_pose_follows_the_wanted_motion(b):
    board = Board(drive=b.drive)
    unstick = _unstick(b, 0)
    for _ in range(int(2 * b.progress.window_s / board.dt)):
        board.set(K.WANTED, MotionCommand(forward=0.5))
        board.set(K.POSE, (board.get(K.POSE)[0] + 0.01, 0.0, 0.0))  # it moves
        assert board.tick(unstick)[0] == Status.FAILURE


def test_stuck_it_backs_out_then_gives_the_ball_up(b, board):
    """Wanted motion, a pose that does not move: after window_s, back out for recover_s;
    after max_recoveries the stage is given up."""
    unstick = _unstick(b, 0)
    board.set(K.WANTED, MotionCommand(left=-0.5))
    recoveries, status = 0, Status.FAILURE
    for _ in range(int(20 * b.progress.window_s / board.dt)):
        status, cmd = board.tick(unstick)
        if status == Status.RUNNING and cmd.forward < 0:
            if unstick.feedback_message.endswith(f"({recoveries + 1})"):
                recoveries += 1
        if status == Status.SUCCESS:
            break
    assert status == Status.SUCCESS and recoveries == b.progress.max_recoveries
    assert board.get(K.SKIPPED) == 1


def _stuck_way(b, board, pose, reds=()):
    """The command of the first recovery from ``pose``, with ``reds`` remembered."""
    unstick = _unstick(b, 0)
    board.set(K.POSE, pose)
    board.set(K.RED_MEMORY, tuple(reds))
    board.set(K.WANTED, MotionCommand(forward=0.5))
    for _ in range(int(2 * b.progress.window_s / board.dt)):
        status, cmd = board.tick(unstick)
        board.set(K.POSE, pose)  # held still: the body does not move
        if status == Status.RUNNING:
            return cmd
    raise AssertionError("no recovery")


def test_stuck_in_the_open_it_backs_straight_out(b, board):
    cmd = _stuck_way(b, board, (2.5, 0.0, 0.0))
    assert cmd.forward == pytest.approx(-b.progress.reverse) and cmd.left == 0.0


def test_stuck_with_a_red_ball_behind_it_steps_out_the_way_the_filters_let_through(b, board):
    """A red ball just behind the body: straight back would be taken out by Keep off red
    balls (the robot once stood still at the time limit so); the recovery goes another way,
    which the filter passes whole, and not toward the ball."""
    from corral.behaviours.filters import KeepOffRed
    behind = (-b.arena.body_length_m / 2 - 0.06, 0.05)
    cmd = _stuck_way(b, board, (2.5, 0.0, 0.0), reds=[behind])
    assert cmd != MotionCommand(forward=-b.progress.reverse)
    assert abs(cmd.forward) + abs(cmd.left) > 0 and cmd.forward <= 0
    assert KeepOffRed(b.avoid, b.arena)(cmd, {K.RED_MEMORY: (behind,)}) == cmd


def test_stuck_backed_against_a_wall_it_steps_out_sideways(b, board):
    """Facing away from the basket wall, its back at the wall's margin: not backwards."""
    x = b.arena.body_length_m / 2 + b.arena.wall_margin_m + 0.01
    cmd = _stuck_way(b, board, (x, 0.0, 0.0))
    assert cmd.forward == 0.0 and abs(cmd.left) == pytest.approx(b.progress.reverse)


def test_toward_the_basket_unstick_never_gives_up(b, board):
    unstick = _unstick(b, None)
    board.set(K.WANTED, MotionCommand(forward=0.5))
    statuses = {board.tick(unstick)[0] for _ in range(int(20 * b.progress.window_s / board.dt))}
    assert Status.SUCCESS not in statuses and Status.RUNNING in statuses
