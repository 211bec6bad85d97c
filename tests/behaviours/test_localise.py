"""Localise alone (behaviours/localise.py): dead reckoning, fixes on landmarks, learned gains."""

from __future__ import annotations

import dataclasses
import math

import pytest

from corral.behaviours import blackboard as K
from corral.perception.geometry import to_frame, wrap
from corral.perception.observation import Observation
from corral.transport.codec import MotionCommand
from tests.behaviour_harness import Board


def _localise(b):
    """A Localise told its drive has no command latency (these tests' truth has none)."""
    from corral.behaviours.localise import Localise
    return Localise(b.localise, b.arena, dataclasses.replace(b.drive, latency_s=0.0))


def _seen_from(pose, world_balls, frame):
    """What a perfect camera at the true ``pose`` reports of ``world_balls`` (colour, x, y)."""
    from corral.perception.observation import Ball
    out = {"blue": [], "red": [], "green": []}
    for colour, x, y in world_balls:
        rx, ry = to_frame((x, y), pose[:2], pose[2])
        if rx > 0.6:
            out[colour].append(Ball(rx, ry, math.hypot(rx, ry), 10.0))
    return Observation(0.0, tuple(out["blue"]), tuple(out["red"]), tuple(out["green"]),
                       frame=frame)


def _error(pose, truth):
    return math.dist(pose[:2], truth[:2]), abs(wrap(pose[2] - truth[2]))


def test_localise_dead_reckons_from_the_known_start(b, board):
    loc = _localise(b)
    board.set(K.POSE, None)
    board.tick(loc)
    assert board.get(K.POSE) == pytest.approx((b.arena.start_x_m, b.arena.start_y_m, 0.0))
    for k in range(90):  # one second at half speed ahead, nothing in view, then stopped
        board.set(K.SENT, MotionCommand(forward=0.5 if k < 30 else 0.0))
        board.tick(loc)
        if k == 29:  # the wheels lag the command (first order), so the body is behind it
            assert board.get(K.POSE)[0] < b.arena.start_x_m + 0.5 * b.drive.forward_full_mps \
                - 0.5 * b.drive.forward_full_mps * b.drive.response_time_s * 0.5
    x, y, yaw = board.get(K.POSE)  # ... and catches up once it stops
    assert x == pytest.approx(b.arena.start_x_m + 0.5 * b.drive.forward_full_mps, abs=1e-4)
    assert y == pytest.approx(0.0) and yaw == pytest.approx(0.0)


def test_pose_error_falls_once_the_green_balls_come_into_view(b, board):
    """Drifted 0.4 m and 12° on the way home; both green balls in view pull it back."""
    loc = _localise(b)
    truth = (1.6, 0.2, math.pi + 0.1)
    board.set(K.POSE, (1.9, -0.1, math.pi + 0.1 + math.radians(12)))
    greens = [("green", b.arena.green_x_m, y) for y in (0.30, -0.30)]
    errors = []
    for k in range(30):  # a second of frames
        board.set(K.OBSERVATION, _seen_from(truth, greens, k))
        board.tick(loc)
        errors.append(_error(board.get(K.POSE), truth))
    assert errors[0][0] < 0.3  # the filter doubted the pose it was told, and took the fix
    assert errors[-1][0] < 0.04 and errors[-1][1] < math.radians(1.5)
    assert all(a[0] >= c[0] - 1e-9 for a, c in zip(errors, errors[1:], strict=False))


def test_far_green_balls_correct_the_pose_less_than_near_ones(b, board):
    """A ball's noise grows with the square of its range (sigma_per_m2): the same offset is
    corrected in smaller steps from 4 m than from 1.2 m."""
    greens = [("green", b.arena.green_x_m, y) for y in (0.30, -0.30)]
    steps = {}
    for x in (1.2, 4.0):
        loc = _localise(b)
        truth = (x, 0.0, math.pi)
        board.set(K.POSE, (x + 0.1, 0.0, math.pi))
        board.set(K.OBSERVATION, _seen_from(truth, greens, 1))
        board.tick(loc)
        steps[x] = 0.1 - _error(board.get(K.POSE), truth)[0]
    assert 0.0 < steps[4.0] < 0.5 * steps[1.2]


def test_a_false_blob_does_not_move_the_pose(b, board):
    """Three landmarks agree; a fourth 'red ball' that is not one is left out of the fit."""
    loc = _localise(b)
    reds = [("red", 2.5, 0.6), ("red", 3.0, -0.5), ("red", 3.5, 0.2)]
    survey = _seen_from((0.45, 0.0, 0.0), reds, 0)
    board.set(K.SURVEY, survey)
    truth = (1.2, 0.1, 0.05)
    board.set(K.POSE, truth)
    seen = _seen_from(truth, [*reds, ("red", 2.3, -0.2)], 1)  # the last is a false blob
    board.set(K.OBSERVATION, seen)
    board.tick(loc)
    err = _error(board.get(K.POSE), truth)
    assert err[0] < 0.01 and err[1] < math.radians(0.5)


def _localise_on_a_drive(b, marks, start):
    """A Localise with ``marks`` surveyed, at ``start``, and the factor by which the true
    drive's speed follows its command each tick (it lags like the calibrated one)."""
    board = Board(drive=b.drive)
    board.set(K.SURVEY, _seen_from((0.45, 0.0, 0.0), marks, 0))
    board.set(K.POSE, tuple(start))
    return board, _localise(b), 1.0 - math.exp(-board.dt / b.drive.response_time_s)


def _localise_tick(board, loc, truth, marks, frame):
    """One frame of ``marks`` seen from ``truth``, one Localise tick, the clock on."""
    board.set(K.OBSERVATION, _seen_from(tuple(truth), marks, frame))
    loc.tick_once()
    board.now += board.dt
    board.set(K.CLOCK, board.now)


def test_the_turn_gain_is_learned_from_fixes(b):
    """The drive turns 20 % less than calibrated: after turns with landmarks in view before
    and after, the learned turn gain is near 0.8."""
    marks = [("red", 2.0, 1.2), ("red", 2.0, -1.2), ("red", 2.4, 0.0), ("red", 0.9, 1.3),
             ("red", 0.9, -1.3), ("blue", 1.8, 0.5)]
    truth = [1.2, 0.0, 0.0]
    board, loc, lag = _localise_on_a_drive(b, marks, truth)
    frame, rate = 1, 0.0
    for turn in (0.5, -0.5, 0.5, -0.5):
        for _ in range(40):  # about 72° of calibrated turn, 58° of true turn
            board.set(K.SENT, MotionCommand(turn=turn))
            rate += lag * (turn - rate)
            truth[2] += b.drive.motion(0, 0, rate, board.dt, (1.0, 1.0, 0.8))[2]
            _localise_tick(board, loc, truth, marks, frame)
            frame += 1
    assert board.get(K.DRIVE_GAINS)[2] == pytest.approx(0.8, abs=0.05)


def test_a_heading_too_far_off_to_match_is_found_again(b, board):
    """The pose is turned 25° off (a wrong turn gain) and 0.2 m out: no ball seen falls
    within the gate of its landmark, yet the two spread landmarks in view agree under a
    searched turn, and over a second of frames the pose comes back to the truth."""
    loc = _localise(b)
    marks = [("blue", 4.1, -0.6), ("red", 3.1, -0.75), ("red", 3.6, 0.5)]
    board.set(K.SURVEY, _seen_from((0.45, 0.0, 0.0), marks, 0))
    truth = (4.1, 0.2, math.radians(-115.0))
    board.set(K.POSE, (4.3, 0.3, truth[2] + math.radians(25.0)))
    start = _error(board.get(K.POSE), truth)
    for frame in range(1, 31):
        board.set(K.OBSERVATION, _seen_from(truth, marks, frame))
        board.tick(loc)
    err = _error(board.get(K.POSE), truth)
    assert math.degrees(start[1]) > 24 and err[0] < 0.05 and math.degrees(err[1]) < 2.0


def test_a_yaw_drift_while_moving_is_learned_and_kept_out_of_the_blind_heading(b):
    """The drive turns 3°/s on its own while it moves (a worn wheel): after driving about
    with landmarks in view, a further 4 s with nothing in view leaves the heading within
    a degree (unlearned, it would be 12° off)."""
    marks = [("red", 3.0, 1.2), ("red", 3.0, -1.2), ("red", 3.4, 0.0), ("red", 4.0, 0.8),
             ("red", 4.0, -0.8), ("blue", 3.8, 0.3)]
    truth = [1.0, 0.0, 0.0]
    board, loc, lag = _localise_on_a_drive(b, marks, truth)
    drift, frame, speed = math.radians(3.0), 1, [0.0, 0.0]
    commands = [MotionCommand(forward=0.3, left=0.2 * (-1) ** k) for k in range(8)]
    blind_from = len(commands) - 2  # the last two legs (4 s) see nothing
    for leg, cmd in enumerate(commands):
        for _ in range(60):  # 2 s a leg
            board.set(K.SENT, cmd)
            speed = [v + lag * (c - v) for v, c in zip(speed, (cmd.forward, cmd.left),
                                                       strict=True)]
            dx, dy, _ = b.drive.motion(speed[0], speed[1], 0.0, board.dt)
            c, s = math.cos(truth[2]), math.sin(truth[2])
            truth = [truth[0] + c * dx - s * dy, truth[1] + s * dx + c * dy,
                     truth[2] + drift * board.dt]
            _localise_tick(board, loc, truth, marks if leg < blind_from else [], frame)
            frame += 1
    assert math.degrees(_error(board.get(K.POSE), truth)[1]) < 1.0


def test_the_response_is_learned_on_a_robot_calibrated_as_answering_at_once(b, settings):
    """Calibrated with no response time (allowed), the simulator's robot answers in 0.15 s:
    short legs with landmarks in view teach the filter most of the 0.15 s. Learned through
    the odometry's sensitivity to the response, which an end-of-step model has none of at 0."""
    from corral.behaviours.localise import Localise
    from tests.sim_wheels import sim_wheels
    drive = dataclasses.replace(b.drive, response_time_s=0.0, latency_s=0.0)
    loc = Localise(b.localise, b.arena, drive)
    start = (b.arena.start_x_m, b.arena.start_y_m, 0.0)
    world = sim_wheels(settings, response_s=0.15, start=start)
    marks = [("red", 2.0, 1.0), ("red", 2.0, -1.0), ("red", 2.5, 0.2), ("blue", 1.6, 0.4),
             ("red", 1.4, -0.5)]
    board = Board()
    board.set(K.POSE, None)
    board.set(K.SURVEY, _seen_from(start, marks, 0))
    legs = [MotionCommand(forward=0.6), MotionCommand(), MotionCommand(left=0.6),
            MotionCommand(), MotionCommand(forward=-0.6), MotionCommand(),
            MotionCommand(left=-0.6), MotionCommand()]
    frame, sent = 1, MotionCommand()
    for _ in range(4):
        for cmd in legs:
            for _ in range(12):  # 0.4 s a leg: the speed changes often
                board.set(K.SENT, sent)
                _localise_tick(board, loc, world.pose, marks, frame)
                world.step(cmd, board.dt)
                sent, frame = cmd, frame + 1
    learned = board.get(K.RESPONSE_ERROR)
    assert 0.08 <= learned <= 0.2, learned


def test_the_fixes_noise_follows_what_their_innovations_show(b):
    """Innovations far smaller than the filter expects (a better camera than assumed) shrink
    the fixes' noise scale to its lower limit; far larger, grow it to the upper; an honest
    average (2 for a point) leaves it."""
    lo, hi = min(b.localise.noise_scale_limits), max(b.localise.noise_scale_limits)
    for nis, expected in ((0.2, lo), (12.0, hi), (2.0, 1.0)):
        loc = _localise(b)
        for _ in range(2000):
            loc.adapt(nis)
        assert loc.noise_scale == pytest.approx(expected), nis


def test_a_false_green_blob_beside_a_true_one_does_not_throw_a_sure_pose(b, board):
    """Squaring up 0.65 m from the basket, sure of the pose: one green ball in view and a
    false green blob (a distractor beyond the wall) at the basket's spacing from it, farther
    off. They make a pair at the spacing, but not where the pose expects the basket: the
    pose stays."""
    from corral.perception.observation import Ball
    loc = _localise(b)
    truth = (0.7, 0.0, math.pi)
    board.set(K.POSE, truth)
    left = to_frame((b.arena.green_x_m, -0.30), truth[:2], truth[2])  # on the robot's left
    false = (left[0] + 0.55, left[1] + 0.24)  # 0.6 m from it, beyond the wall
    greens = tuple(Ball(x, y, math.hypot(x, y), 10.0) for x, y in (left, false))
    for frame in range(1, 10):
        board.set(K.OBSERVATION, Observation(0.0, (), (), greens, frame=frame))
        board.tick(loc)
    assert _error(board.get(K.POSE), truth)[0] < 0.05
