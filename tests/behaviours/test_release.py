"""Release alone (behaviours/release.py): lift, push in, reverse the roller."""

from __future__ import annotations

import math

import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.release import CheckRelease, Release
from corral.perception.geometry import Pose2
from corral.transport.codec import STOP, MotionCommand
from tests.behaviour_harness import look_until_done


def test_release_counts_the_lift_already_up_and_not_one_broken_by_a_stop(b, board):
    """Lifted during the final approach, the release need not wait for the lift again; a
    STOP in between (the lift came down) makes it wait the whole lift_s."""
    def ticks_to_push(sent):
        board.set(K.LIFTED_AT, board.now - b.release.lift_s)
        board.set(K.SENT, sent)
        release, n = Release(b.release), 0
        while board.tick(release)[1].forward == 0.0:
            n += 1
        return n
    assert ticks_to_push(MotionCommand(forward=1.0, lift=1.0)) == 0
    assert ticks_to_push(STOP) == pytest.approx(b.release.lift_s / board.dt, abs=1.01)


def test_release_lifts_pushes_reverses(b, board):
    release = Release(b.release)
    phases = []
    status = Status.RUNNING
    while status == Status.RUNNING:
        status, cmd = board.tick(release)
        phases.append(cmd)
    assert status == Status.SUCCESS
    assert phases[0] == MotionCommand(lift=1.0)
    lifting = sum(1 for c in phases[:-1] if c == MotionCommand(lift=1.0))  # not "released"
    assert lifting == pytest.approx(b.release.lift_s / board.dt, abs=1.5)
    pushing = [c for c in phases if c.forward > 0]  # pushing in with the roller reversed
    assert pushing and all(c == MotionCommand(forward=b.release.push_speed, lift=1.0,
                                              roller=1.0) for c in pushing)
    assert len(pushing) == pytest.approx(b.release.push_s / board.dt, abs=1.01)
    assert MotionCommand(lift=1.0, roller=1.0) in phases
    reversing = sum(1 for c in phases if c.roller == 1.0)
    assert reversing == pytest.approx(b.release.reverse_s / board.dt, abs=1.01)


def test_release_pushes_in_to_the_basket_before_it_lets_the_balls_go(b):
    """The final approach ended with the body short of the basket (slow wheels still
    running on, or a keep-off that stopped it early): the release pushes in with the roller
    still, and reverses it only once the front is, by the pose, at the basket wall."""
    import dataclasses
    import math

    from tests.behaviour_harness import Board
    board = Board(drive=dataclasses.replace(b.drive, response_time_s=0.0, latency_s=0.0))
    board.set(K.POSE, (0.5, 0.0, math.pi))  # the front 0.3 m from the basket wall
    board.set(K.LIFTED_AT, board.now - b.release.lift_s)
    board.set(K.SENT, MotionCommand(forward=1.0, lift=1.0))
    release = Release(b.release, b.arena)
    pushed = 0
    while (cmd := board.tick(release)[1]).roller == 0.0:
        assert cmd.forward == b.release.push_speed and cmd.lift == 1.0
        pushed += 1
    front = board.get(K.POSE)[0] - b.arena.body_length_m / 2
    step = b.release.push_speed * b.drive.forward_full_mps * board.dt
    # let go at the basket, not short of it: the front reached it, and that ended the push,
    # not the push's time limit
    assert b.release.front_within_m - 2 * step <= front <= b.release.front_within_m + 0.01
    assert pushed * board.dt < b.release.reach_max_s - 0.2 and release.at_wall()


def _at_the_basket(b):
    from tests.behaviour_harness import Board
    board = Board(drive=b.drive)
    board.set(K.POSE, (0.42, 0.0, math.pi))  # the mouth at the basket, facing its wall
    board.set(K.DELIVERED, 3)
    board.set(K.HOMEWARD, True)
    return board, CheckRelease(b.release, b.fetch, b.memory, b.arena)


def test_after_the_release_it_backs_off_to_look_and_finds_nothing_spilled(b):
    board, check = _at_the_basket(b)
    status, backed = look_until_done(board, check, 2 * b.release.look_s)
    assert status == Status.SUCCESS and backed
    assert board.get(K.DELIVERED) == 3 and board.get(K.HOMEWARD)


def test_a_ball_seen_where_the_mouth_let_go_spilled_and_sends_the_delivery_round_again(b):
    board, check = _at_the_basket(b)
    mouth = Pose2(0.42, 0.0, math.pi).apply((b.arena.mouth_x_m + 0.05, 0.0))
    status = Status.RUNNING
    for frame in range(int(2 * b.fetch.check_s / board.dt)):
        ahead = Pose2(*board.get(K.POSE)).relative(mouth)
        board.see(blue=[ahead] if ahead[0] >= b.fetch.look_from_m else [], frame=frame)
        status, _ = board.tick(check)
        if status != Status.RUNNING:
            break
    assert status == Status.FAILURE
    assert board.get(K.DELIVERED) == 2 and not board.get(K.HOMEWARD)
