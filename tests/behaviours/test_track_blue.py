"""TrackBlue alone (behaviours/track_blue.py): the bands, the turn, the push, and the ball it
keeps."""

from __future__ import annotations

import dataclasses
import math

import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.track_blue import TrackBlue
from corral.transport.codec import STOP, MotionCommand


def test_track_blue_fails_without_a_blue_ball(b, board):
    board.plan()
    assert board.tick(TrackBlue(0, b.track, b.drive, b.arena))[0] == Status.FAILURE


def test_track_blue_bands_and_speeds(b, board):
    board.plan()
    track = TrackBlue(0, b.track, b.drive, b.arena)
    board.see(blue=[(2.5, 0.10)])  # far, inside the wide band: no sideways move, fast,
    turn = b.track.turn_gain * math.atan2(0.10, 2.5)  # turning toward it (the curve)
    assert board.tick(track)[1] == MotionCommand(forward=b.track.far_speed,
                                                 turn=pytest.approx(turn))
    board.see(blue=[(2.5, 0.30)])  # far, outside it: sideways correction to the left too
    cmd = board.tick(track)[1]
    assert cmd.forward == b.track.far_speed and cmd.left > 0 and cmd.turn > 0
    board.see(blue=[(0.8, 0.10)])  # near: the narrow band applies, medium speed
    cmd = board.tick(track)[1]
    assert cmd.forward == b.track.medium_speed and cmd.left > 0
    board.see(blue=[(2.0, -1.0)])  # far off to the right: the turn is capped
    assert board.tick(track)[1].turn == -b.track.max_turn


def test_track_blue_turns_toward_its_ball_only_with_a_turn_gain(b, board):
    board.plan()
    sideways = dataclasses.replace(b.track, turn_gain=0.0)
    board.see(blue=[(2.5, 0.30)])
    cmd = board.tick(TrackBlue(0, sideways, b.drive, b.arena))[1]
    assert cmd.turn == 0.0 and cmd.left > 0


def test_track_blue_forced_push_then_collected(b, board):
    board.plan()
    track = TrackBlue(0, b.track, b.drive, b.arena)
    board.see(blue=[(0.58, 0.02)])
    status, cmd = board.tick(track)
    assert status == Status.RUNNING and cmd == MotionCommand(forward=b.track.push_speed)
    assert board.get(K.PUSHING)
    board.see()  # the ball has gone under the camera: the push goes on regardless
    pushes = 1
    while (status := board.tick(track)[0]) == Status.RUNNING:
        pushes += 1
    assert status == Status.SUCCESS and board.get(K.COLLECTED) == 1
    assert not board.get(K.PUSHING)
    distance = 0.58 - b.arena.mouth_x_m + b.track.push_past_m
    speed = b.track.push_speed * b.drive.forward_full_mps  # from rest: the wheels' lag too
    assert pushes == pytest.approx((distance / speed + b.drive.response_time_s) / board.dt,
                                   abs=1.5)


def test_track_blue_push_held_back_goes_on_until_the_ball_is_in(b, board):
    """A push that the filters slow (a red ball near) ends when the ball, dead-reckoned from
    what was sent, is in, not at the time a full-speed push would take; and a push that
    never gets anywhere gives up after push_patience times that time."""
    board.plan()
    track = TrackBlue(0, b.track, b.drive, b.arena)
    board.see(blue=[(0.58, 0.0)])
    board.tick(track)
    board.see()
    halved = dataclasses.replace(STOP, forward=b.track.push_speed / 2)
    ticks = 0
    while track.status == Status.RUNNING or ticks == 0:
        track.tick_once()  # the tick as the runner would run it, the wheels at half the push
        board.set(K.SENT, halved)
        board.now += board.dt
        board.set(K.CLOCK, board.now)
        ticks += 1
    distance = 0.58 - b.arena.mouth_x_m + b.track.push_past_m
    full = distance / (b.track.push_speed * b.drive.forward_full_mps) / board.dt
    assert track.status == Status.SUCCESS and ticks > 1.8 * full
    board.see(blue=[(0.58, 0.0)])
    stuck = TrackBlue(0, b.track, b.drive, b.arena)
    board.tick(stuck)
    board.see()
    ticks = 0
    while stuck.status == Status.RUNNING:
        stuck.tick_once()
        board.set(K.SENT, STOP)  # nothing moves: the push ends on its deadline
        board.now += board.dt
        board.set(K.CLOCK, board.now)
        ticks += 1
    assert ticks == pytest.approx(b.track.push_patience * full
                                  + b.drive.run_on_s() / board.dt, abs=1.5)


def test_track_blue_ball_lost_mid_track_fails_at_once(b, board):
    board.plan()
    track = TrackBlue(0, b.track, b.drive, b.arena)
    board.see(blue=[(2.0, 0.0)])
    assert board.tick(track)[0] == Status.RUNNING
    board.see()  # lost at 2 m: no stale position is used
    assert board.tick(track)[0] == Status.FAILURE


def test_track_blue_takes_the_nearest_ball_in_the_corridor(b, board):
    board.plan()
    track = TrackBlue(0, b.track, b.drive, b.arena)
    board.see(blue=[(2.4, -0.12), (3.2, 0.01)])  # far one nearer the image centre
    cmd = board.tick(track)[1]
    assert cmd.forward == b.track.far_speed and cmd.left == 0.0  # the near one is in band
    board.see(blue=[(0.58, -0.12), (1.4, 0.0)])
    assert board.tick(track)[1].left < 0  # lines up with the near one, to the right


def test_the_push_keeps_a_ball_it_no_longer_sees_on_the_mouth(b, board):
    """The rough turn is still dying out when the push begins: the body turns on, left,
    after the ball has gone under the camera. The push steers by where that motion puts
    the ball, sideways to the right, instead of driving straight on past it."""
    board.plan()
    track = TrackBlue(0, b.track, b.drive, b.arena)
    board.set(K.SENT, MotionCommand(turn=0.6))  # the last tick of the turn
    board.see(blue=[(0.58, 0.0)])
    status, cmd = board.tick(track)
    assert status == Status.RUNNING and cmd == MotionCommand(forward=b.track.push_speed)
    board.see()
    lefts = [board.tick(track)[1].left for _ in range(6)]
    assert all(left < 0.0 for left in lefts)


def test_lining_up_that_cannot_finish_pushes_with_the_ball_inside_the_mouth(b, board):
    """The ball sits 8 cm off the centreline and the sideways correction never arrives (the
    red-ball filter holds it back): after line_up_s the push goes, the ball being inside
    the mouth all the same."""
    board.plan()
    track = TrackBlue(0, b.track, b.drive, b.arena)
    board.see(blue=[(0.58, -0.08)])
    status, cmd = board.tick(track)
    assert cmd.forward == 0.0 and cmd.left < 0  # lining up first
    ticks = 1
    while cmd.forward == 0.0:
        status, cmd = board.tick(track)
        ticks += 1
    assert cmd == MotionCommand(forward=b.track.push_speed)
    assert ticks * board.dt == pytest.approx(b.track.line_up_s, abs=2 * board.dt)


def test_a_ball_taken_for_another_stage_is_not_looked_for_again(b, board):
    """The tracker met stage 2's ball first: at the end of that push the ball nearest the
    mouth is marked taken, so stage 2 then aims at the next planned ball not taken."""
    from corral.behaviours.plan import planned_target
    start = (0.45, 0.0, 0.0)
    plan = board.plan(targets=((2.0, 0.0), (3.0, 1.0), (3.0, -1.0)))
    board.set(K.POSE, (3.45 - b.arena.mouth_x_m - 0.02, 1.0, 0.0))  # mouth at stage 2's ball
    track = TrackBlue(0, b.track, b.drive, b.arena, start)
    board.see(blue=[(0.55, 0.0)])
    status = board.tick(track)[0]
    board.see()
    while status == Status.RUNNING and board.get(K.COLLECTED) == 0:
        status = board.tick(track)[0]
    assert board.get(K.TAKEN) == (1,)
    assert planned_target(plan, 1, start, board.get(K.TAKEN)) == pytest.approx((3.45, -1.0))
    assert planned_target(plan, 0, start, board.get(K.TAKEN)) == pytest.approx((2.45, 0.0))


def test_track_blue_pushes_on_for_a_ball_on_the_way(b, board):
    board.plan(order=(1,), collected_by=(2,))  # stop 1 has a ball on the way
    track = TrackBlue(0, b.track, b.drive, b.arena)
    board.see(blue=[(0.58, 0.0)])
    while board.get(K.COLLECTED) == 0:
        status, _ = board.tick(track)
    assert status == Status.RUNNING  # one more ball to go at this stop
    board.see(blue=[(0.58, 0.0)])
    while (status := board.tick(track)[0]) == Status.RUNNING:
        pass
    assert status == Status.SUCCESS and board.get(K.COLLECTED) == 2


@pytest.mark.parametrize("margins", [True, False], ids=["held-to-its-doubt", "to-its-mean"])
def test_the_push_goes_on_until_the_ball_is_in_on_a_weak_drive_and_slow_wheels(b, settings,
                                                                               margins):
    """Wheels 15 % weak (not yet learned), 0.35 s response, 0.1 s latency (calibrated): the
    push holds its dead-reckoned ball to k σ of the forward gain's doubt over the blind
    travel, and ends with the ball truly ``push_past_m`` past the mouth's middle, as the push
    means to; pushed by the mean alone, it stops short of that."""
    from corral.perception.geometry import to_frame
    from tests.behaviour_harness import Board
    from tests.sim_wheels import sim_wheels
    calibrated = dataclasses.replace(b.drive, response_time_s=0.35, latency_s=0.10)
    board = Board(drive=calibrated, wheels=sim_wheels(settings, response_s=0.35, latency_s=0.10,
                                                      gains=(0.85, 1.0, 1.0)))
    board.plan()
    board.set(K.GAINS_SIGMA, (0.12, 0.12, 0.12))  # the pose filter's doubt, early on
    track = TrackBlue(0, b.track, calibrated, b.arena, margins=b.margins if margins else None)
    ball = (0.45 + 0.58, 0.0)  # just inside the near band, ahead
    status = Status.RUNNING
    for _ in range(int(10 / board.dt)):
        pose = board.get(K.POSE)
        seen = to_frame(ball, pose[:2], pose[2])
        board.see(blue=[seen] if seen[0] >= 0.55 else [])  # the camera's blind zone
        status = board.tick(track)[0]
        if status != Status.RUNNING or board.get(K.COLLECTED):
            break
    pose = board.get(K.POSE)  # where the push ended (what comes next may back off)
    ahead = to_frame(ball, pose[:2], pose[2])[0]
    assert board.get(K.COLLECTED) == 1
    past = b.arena.mouth_x_m - b.track.push_past_m  # where the push means the ball to be
    assert (ahead <= past) == margins
