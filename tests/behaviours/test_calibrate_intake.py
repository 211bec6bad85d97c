"""The intake calibration's behaviours alone (behaviours/calibrate_intake.py), each on a
blackboard the test writes: the line-up, the push, the drives, the looks, the let-out."""

from __future__ import annotations

import math

from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.algorithms.intake import CountedPush, PushStart
from corral.behaviours.calibrate_intake import (
    ConfirmIn,
    Counted,
    DeadReckon,
    DriveAlong,
    LetOut,
    LineUp,
    LookForRefused,
    PushAt,
    Refused,
)
from corral.perception.geometry import Pose2
from corral.transport.codec import MotionCommand

AREA = (0.236, math.inf, 1.0)  # ahead of the mouth, a metre either side


def test_dead_reckon_moves_the_travel_by_the_commands_sent(settings, board):
    reckon, drive = DeadReckon(settings.behaviours.drive), settings.behaviours.drive
    for _ in range(60):
        board.set(K.SENT, MotionCommand(forward=0.5))
        board.tick(reckon)
    # two seconds at half of full scale, less the latency and the response's lag
    travel = board.get(K.INTAKE_TRAVEL)
    assert 0.5 * drive.forward_full_mps * (2 - drive.latency_s - drive.response_time_s) - 0.02 \
        < travel.x < 0.5 * drive.forward_full_mps * 2
    assert abs(travel.y) < 1e-9 and abs(travel.yaw) < 1e-9


def test_line_up_waits_for_a_ball_then_centres_and_faces_it(settings, board):
    line_up = LineUp("Line up", settings.calibrate_intake, settings.behaviours.drive)
    status, cmd = board.tick(line_up)
    assert status == Status.RUNNING and cmd == MotionCommand()  # nothing in view: it waits
    assert "place a blue ball" in line_up.feedback_message
    board.see(blue=[(0.8, 0.05)])
    status, cmd = board.tick(line_up)
    assert status == Status.RUNNING and cmd.left > 0 and cmd.turn > 0 and cmd.forward == 0
    board.see(blue=[(0.8, 0.005)])
    status, cmd = board.tick(line_up)
    assert status == Status.SUCCESS and cmd == MotionCommand()
    board.see(blue=[(1.5, 0.0)])  # farther than far_m: driven up to
    assert board.tick(line_up)[1].forward > 0


def test_push_at_drives_at_the_pace_past_the_mouth_and_writes_its_start(settings, board):
    drive, arena = settings.behaviours.drive, settings.behaviours.arena
    push = PushAt("push", 0.3, settings.calibrate_intake, arena, drive)
    board.see(blue=[(0.75, 0.0)], red=[])
    board.set(K.INTAKE_TRAVEL, Pose2(0.0, 0.0, 0.0))
    status, cmd = board.tick(push)
    assert status == Status.RUNNING and cmd.forward == 0.3 / drive.forward_full_mps
    assert cmd.lift == 0.0 and cmd.roller == 0.0  # the mouth down, taking in
    start = board.get(K.INTAKE_ORIGIN)
    assert start.pose == Pose2(0.0, 0.0, 0.0) and start.ball == (0.75, 0.0)
    board.see()  # the ball out of view: dead-reckoned from here
    mouth = arena.body_length_m / 2 - arena.mouth_depth_m / 2
    board.set(K.INTAKE_TRAVEL, Pose2(0.75 - mouth + 0.06, 0.0, 0.0))
    assert board.tick(push) == (Status.SUCCESS, MotionCommand())


def test_push_at_fails_with_no_ball_ahead(settings, board):
    push = PushAt("push", 0.3, settings.calibrate_intake, settings.behaviours.arena,
                  settings.behaviours.drive)
    assert board.tick(push)[0] == Status.FAILURE


def test_drive_along_goes_back_to_the_pushs_start(settings, board):
    board.set(K.INTAKE_ORIGIN, PushStart(0.0, Pose2(0.0, 0.0, 0.0)))
    board.set(K.INTAKE_TRAVEL, Pose2(0.5, 0.0, 0.0))
    back = DriveAlong("Back", 0.0, 0.5, settings.behaviours.drive)
    status, cmd = board.tick(back)
    assert status == Status.RUNNING and cmd.forward < 0
    board.set(K.INTAKE_TRAVEL, Pose2(0.005, 0.0, 0.0))
    assert board.tick(back) == (Status.SUCCESS, MotionCommand())


def look_with(board, look, frames) -> Status:
    status = Status.RUNNING
    for k, blue in enumerate(frames):
        board.see(blue=blue, frame=k)
        status, _ = board.tick(look)
    return status


def test_look_for_refused_counts_a_still_ball_ahead_and_not_a_passing_blob(settings, board):
    test = settings.calibrate_intake
    board.set(K.INTAKE_ORIGIN, PushStart(2.0, Pose2(0.0, 0.0, 0.0), ball=(0.75, 0.0)))
    look = LookForRefused("Look", 0, 0.3, test, AREA, "refused", None)
    blobs = [[(0.5 + 0.1 * k, 0.4 - 0.07 * k)] for k in range(test.seen_frames)]  # elsewhere each
    assert look_with(board, look, blobs) == Status.RUNNING
    assert look_with(board, look, [[(1.2, 0.2)]] * test.seen_frames) == Status.SUCCESS
    assert board.get(K.INTAKE_PUSHES) == [CountedPush(0, 0.3, "refused", 2.0)]
    assert Refused(0).update() == Status.SUCCESS and Counted(0).update() == Status.SUCCESS


def test_a_ball_still_where_it_was_was_not_reached_not_refused(settings, board):
    test = settings.calibrate_intake
    board.set(K.INTAKE_ORIGIN, PushStart(2.0, Pose2(0.0, 0.0, 0.0), ball=(0.75, 0.0)))
    look = LookForRefused("Look", 0, 0.3, test, AREA, "refused", None)
    look_with(board, look, [[(0.76, 0.01)]] * test.seen_frames)
    assert [p.outcome for p in board.get(K.INTAKE_PUSHES)] == ["unclear"]
    assert Counted(0).update() == Status.FAILURE and Refused(0).update() == Status.FAILURE


def test_a_distractor_in_view_at_the_push_is_not_the_ball_refused(settings, board):
    test = settings.calibrate_intake
    board.set(K.INTAKE_ORIGIN, PushStart(2.0, Pose2(0.0, 0.0, 0.0), others=((1.5, -0.3),)))
    look = LookForRefused("Look", 0, 0.3, test, AREA, "refused", None)
    frames = [[(1.5, -0.3)]] * int(test.look_s / board.dt + 2)
    assert look_with(board, look, frames) == Status.SUCCESS  # the look is over
    assert board.get(K.INTAKE_PUSHES) == []  # nothing refused


def test_confirm_in_counts_the_ball_that_came_out_else_unclear(settings, board):
    test = settings.calibrate_intake
    board.set(K.INTAKE_ORIGIN, PushStart(5.0, Pose2(0.0, 0.0, 0.0)))
    seen = ConfirmIn("See it", 3, 0.4, test, (0.236, 1.1, 0.2), "in", "unclear")
    look_with(board, seen, [[(0.75, 0.0)]] * test.seen_frames)
    unseen = ConfirmIn("See it", 4, 0.4, test, (0.236, 1.1, 0.2), "in", "unclear")
    look_with(board, unseen, [[]] * int(test.look_s / board.dt + 2))
    assert [(p.slot, p.outcome) for p in board.get(K.INTAKE_PUSHES)] == [(3, "in"),
                                                                         (4, "unclear")]


def test_let_out_lifts_and_reverses_the_roller_for_its_time(board):
    let_out = LetOut("Let it out", 0.5)
    commands = []
    status = Status.RUNNING
    while status == Status.RUNNING:
        status, cmd = board.tick(let_out)
        commands.append(cmd)
    assert all(c.lift == 1.0 and c.roller == 1.0 for c in commands[:-1])
    assert commands[-1].roller == 0.0 and len(commands) * board.dt >= 0.5
