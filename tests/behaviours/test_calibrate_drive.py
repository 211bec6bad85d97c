"""The drive calibration's behaviours alone (behaviours/calibrate_drive.py): the timed moves, the
green balls, the return to the start."""

from __future__ import annotations

import math

import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.algorithms.calibrate_drive import (
    Move,
)
from corral.behaviours.calibrate_drive import (
    MoveDone,
    ReturnToStart,
    SeeGreens,
    TimedMove,
    basket_pose,
)
from corral.perception.geometry import Pose2


def test_timed_move_holds_then_stops_then_records(settings, board):
    move = TimedMove("left at 0.30", "left", 0.3, hold_s=0.5, settle_s=0.3)
    commands = []
    status = Status.RUNNING
    while status == Status.RUNNING:
        status, cmd = board.tick(move)
        commands.append(cmd.left)
    held = [c for c in commands if c == 0.3]
    assert 0.5 <= len(held) * board.dt <= 0.5 + board.dt + 1e-9 and commands[-1] == 0.0
    (recorded,) = board.get(K.DRIVE_MOVES)
    assert recorded.axis == "left"
    assert recorded.hold_s == pytest.approx(len(held) * board.dt)  # as held, tick by tick
    assert board.tick(MoveDone("left at 0.30"))[0] == Status.SUCCESS
    assert board.tick(MoveDone("right at 0.30"))[0] == Status.FAILURE


def test_once_the_moves_have_begun_the_green_balls_are_not_asked_for_again(board):
    """After the safety guard held the robot mid-probe (a turn may leave one green ball out
    of view), the moves go on: only the very start needs both green balls at once."""
    from corral.behaviours.calibrate_drive import MovesBegun
    assert board.tick(MovesBegun())[0] == Status.FAILURE
    board.set(K.DRIVE_MOVES, [Move("probe turn left at 0.30", "turn", 0.3, 1.0, 1.5, 3.0,
                                   kind="probe")])
    assert board.tick(MovesBegun())[0] == Status.SUCCESS


def test_see_greens_waits_then_fails_without_them(settings, board):
    see = SeeGreens(settings.behaviours.arena, wait_s=0.2)
    board.set(K.RAW_OBSERVATION, None)
    status = board.tick(see)[0]
    while status == Status.RUNNING:
        status = board.tick(see)[0]
    assert status == Status.FAILURE and board.now >= 0.2


def test_basket_pose_takes_the_pair_at_the_basket_s_spacing(settings):
    from corral.perception.geometry import to_frame
    from corral.perception.observation import Ball, Observation
    arena = settings.behaviours.arena
    pose = Pose2(1.6, 0.1, math.pi - 0.05)
    greens = [to_frame((arena.green_x_m, side * arena.green_half_spacing_m), pose.xy, pose.yaw)
              for side in (1, -1)]
    over_the_wall = (2.4, 0.1)  # a green thing beyond the basket wall
    balls = tuple(Ball(x, y, math.hypot(x, y), 10.0) for x, y in [*greens, over_the_wall])
    found = basket_pose(Observation(0.0, (), (), balls), arena)
    assert found == pytest.approx(pose, abs=1e-9)


def test_return_to_start_refuses_to_chase_a_pose_far_from_the_start(settings, board):
    back = ReturnToStart("Back", settings.behaviours.drive)
    start = [(k / 30, Pose2(1.6, 0.0, math.pi)) for k in range(15)]
    board.set(K.DRIVE_POSES, start + [(board.now, Pose2(1.6, 0.1, math.pi))] * 8)
    status, cmd = board.tick(back)
    # 10 cm toward world +y, facing world -x: the start lies to the robot's left
    assert status == Status.RUNNING and cmd.left > 0 and cmd.forward == cmd.turn == 0.0
    board.set(K.DRIVE_POSES, start + [(board.now + k / 30, Pose2(0.5, 1.0, math.pi))
                                      for k in range(9)])
    assert board.tick(back)[0] == Status.FAILURE  # 1.5 m off: a wrong pose, not a drift
