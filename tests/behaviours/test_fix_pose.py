"""FixPose alone (behaviours/fix_pose.py): too unsure to pass safely, it looks first."""

from __future__ import annotations

import math

import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.fix_pose import FixPose


def _cov(sigma):
    return ((sigma * sigma, 0.0, 0.0), (0.0, sigma * sigma, 0.0), (0.0, 0.0, 1e-4))


def _fix(b):
    return FixPose(b.fix_pose, b.arena, "1", b.drive.turn_rate(b.fix_pose.turn_speed))


def test_a_sure_pose_lets_the_leg_drive(b, board):
    board.set(K.POSE_COV, _cov(b.fix_pose.lost_m / 2))
    assert board.tick(_fix(b))[0] == Status.FAILURE


def test_an_unsure_pose_in_the_open_drives_on(b, board):
    board.set(K.POSE, (2.5, 0.0, 0.0))  # nothing near to keep off
    board.set(K.POSE_COV, _cov(b.fix_pose.lost_m * 2))
    assert board.tick(_fix(b))[0] == Status.FAILURE


def test_an_unsure_pose_turns_toward_the_basket_until_a_fix_brings_sigma_down(b, board):
    board.set(K.POSE, (3.0, -1.0, 0.0))  # near the wall; the basket behind, on the left
    board.set(K.POSE_COV, _cov(b.fix_pose.lost_m * 2))
    fix = _fix(b)
    status, cmd = board.tick(fix)
    assert status == Status.RUNNING and cmd.turn == b.fix_pose.turn_speed
    assert cmd.forward == cmd.left == 0.0
    board.set(K.POSE_COV, _cov((b.fix_pose.lost_m + b.fix_pose.found_m) / 2))
    assert board.tick(fix)[0] == Status.RUNNING  # under the limit, not yet found
    board.set(K.POSE_COV, _cov(b.fix_pose.found_m / 2))  # the green balls came into view
    assert board.tick(fix)[0] == Status.FAILURE


def test_a_look_that_finds_nothing_ends_and_waits_for_the_pose_to_grow(b):
    """It ends once the pose has turned ``look_deg``, on a drive turning 40 % less than its
    calibration: by the angle turned, not by the time the turn should have taken."""
    from tests.behaviour_harness import Board
    board = Board(drive=b.drive, gains=(1.0, 1.0, 0.6))
    board.set(K.POSE, (4.5, 0.0, 0.0))  # near the end wall
    board.set(K.POSE_COV, _cov(b.fix_pose.lost_m * 2))
    fix = _fix(b)
    ticks = 0
    while board.tick(fix)[0] == Status.RUNNING:
        ticks += 1
    turned = abs(board.get(K.POSE)[2])
    assert math.degrees(turned) == pytest.approx(b.fix_pose.look_deg, abs=3.0)
    timed = ticks * board.dt * b.drive.turn_rate(b.fix_pose.turn_speed)
    assert math.degrees(timed) > b.fix_pose.look_deg / 0.6 - 5  # it took the slow turn's time
    assert board.tick(fix)[0] == Status.FAILURE  # the same doubt: the leg goes on
    board.set(K.POSE_COV, _cov(b.fix_pose.lost_m * 2 * b.fix_pose.again_factor * 1.1))
    assert board.tick(fix)[0] == Status.RUNNING  # grown: it looks again


def test_it_never_turns_on_the_spot_beside_a_red_ball(b, board):
    board.set(K.POSE_COV, _cov(b.fix_pose.lost_m * 2))
    board.set(K.RED_MEMORY, ((0.1, 0.25),))
    assert board.tick(_fix(b))[0] == Status.FAILURE


def test_a_look_that_cannot_turn_ends_after_twice_its_time(b, board):
    """The body held (the pose does not turn): the look ends all the same."""
    board.set(K.POSE, (4.5, 0.0, 0.0))
    board.set(K.POSE_COV, _cov(b.fix_pose.lost_m * 2))
    fix = _fix(b)
    ticks = 0
    while board.tick(fix)[0] == Status.RUNNING:
        ticks += 1
    expected = 2 * math.radians(b.fix_pose.look_deg) / b.drive.turn_rate(b.fix_pose.turn_speed)
    assert ticks * board.dt == pytest.approx(expected, abs=2 * board.dt)


def test_a_look_keeps_its_way_round_past_the_basket(b):
    """The basket out of range ahead: the look turns one way, past its bearing, never
    back and forth about it (it had dithered for 11 s, finding nothing)."""
    from tests.behaviour_harness import Board
    board = Board(drive=b.drive)
    board.set(K.POSE, (4.5, 0.3, math.pi - 0.05))  # the basket 4.5 m off, just to the right
    board.set(K.POSE_COV, _cov(b.fix_pose.lost_m * 2))
    fix, turns = _fix(b), []
    while (step := board.tick(fix))[0] == Status.RUNNING:
        turns.append(step[1].turn)
    assert turns and all(t == turns[0] for t in turns)  # one way round, to look_deg


def test_no_look_interrupts_an_approach_to_a_ball_in_view(b, board):
    """Near a wall with an unsure pose, a blue ball 0.6 m ahead in view: the approach
    steers by the camera, so no look begins (it turned the robot off its ball); nor does
    it begin again at once when the ball is under the camera, until the pose grows."""
    board.set(K.POSE, (3.0, -1.0, 0.0))
    board.set(K.POSE_COV, _cov(b.fix_pose.lost_m * 2))
    fix = _fix(b)
    board.see(blue=[(0.6, 0.02)])
    assert board.tick(fix)[0] == Status.FAILURE
    board.see()  # too near to be seen now: the push's
    assert board.tick(fix)[0] == Status.FAILURE
    board.set(K.POSE_COV, _cov(b.fix_pose.lost_m * 2 * b.fix_pose.again_factor * 1.1))
    assert board.tick(fix)[0] == Status.RUNNING  # grown well past: it looks
