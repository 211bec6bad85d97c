"""Every behaviour alone, against a blackboard the test writes: statuses over ticks, the
commands emitted, and the edge cases."""

from __future__ import annotations

import dataclasses
import math

import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.align_goal import AlignToGoal
from corral.behaviours.avoid_red import RedInPath, avoid_red
from corral.behaviours.ball_done import BallDone
from corral.behaviours.memory import RememberRed
from corral.behaviours.plan import Plan, Survey
from corral.behaviours.release import Release
from corral.behaviours.rotate import HOME, RotateRoughAngle
from corral.behaviours.safety import SafeToMove, Stop
from corral.behaviours.search import SearchBlue, SearchGoal
from corral.behaviours.track_blue import TrackBlue
from corral.perception.geometry import to_frame, wrap
from corral.perception.observation import Observation
from corral.transport.codec import STOP, MotionCommand
from tests.behaviour_harness import Board, balls

# -- safety ---------------------------------------------------------------------------------

def test_safe_to_move_needs_fresh_observation_and_link(b, board):
    safe = SafeToMove(b.safety)
    assert board.tick(safe)[0] == Status.SUCCESS
    board.see(stamp=board.now - 0.5)  # half a second old
    assert board.tick(safe)[0] == Status.FAILURE
    board.see()
    board.set(K.LINK_HEALTHY, False)
    assert board.tick(safe)[0] == Status.FAILURE
    board.set(K.LINK_HEALTHY, True)
    board.set(K.OBSERVATION, None)
    assert board.tick(safe)[0] == Status.FAILURE


def test_a_late_frame_is_fresh_by_its_arrival_until_it_is_too_late(b, board):
    """A camera 100 ms late: the frame's age counts from its arrival, not its capture;
    beyond ``max_latency_s`` it is too old to steer by."""
    import dataclasses
    safe = SafeToMove(b.safety)
    late = Observation(board.now - 0.1, balls([(2.0, 0.0)]), received=board.now)
    board.set(K.OBSERVATION, late)
    assert board.tick(safe)[0] == Status.SUCCESS and "0.10 s late" in safe.feedback_message
    board.set(K.OBSERVATION, dataclasses.replace(late, stamp=board.now - 0.2,
                                                 received=board.now - 0.2))
    assert board.tick(safe)[0] == Status.FAILURE and "old" in safe.feedback_message
    too_late = b.safety.max_latency_s + 0.05
    board.set(K.OBSERVATION, dataclasses.replace(late, stamp=board.now - too_late,
                                                 received=board.now))
    assert board.tick(safe)[0] == Status.FAILURE and "after its capture" in \
        safe.feedback_message


def test_confirm_balls_moves_a_late_frame_by_the_motion_since_its_capture(settings):
    """Driving ahead at 0.5 m/s, a frame captured 0.1 s ago shows a ball about 5 cm farther
    than it now is; ConfirmBalls hands it out where it stands now."""
    from corral.behaviours.memory import ConfirmBalls
    board = Board()
    confirm = ConfirmBalls(settings.confirm, settings.behaviours.drive)
    board.set(K.RAW_OBSERVATION, None)
    board.set(K.SENT, MotionCommand(forward=1.0))
    for _ in range(30):  # a second at full speed: the wheels are up to speed
        board.tick(confirm)
        board.set(K.SENT, MotionCommand(forward=1.0))
    seen = []
    for k in range(3):  # the same ball, each frame captured 0.1 s before it arrives
        truth_at_capture = 2.0 + 0.5 * 0.1
        board.set(K.RAW_OBSERVATION, Observation(board.now - 0.1, balls(
            [(truth_at_capture, 0.0)]), frame=k, received=board.now))
        board.tick(confirm)
        board.set(K.SENT, MotionCommand(forward=1.0))
        obs = board.get(K.OBSERVATION)
        seen += [b.x for b in obs.blue]
    assert seen and all(x == pytest.approx(2.0, abs=0.01) for x in seen), seen


def test_stop_commands_stop_and_keeps_running(board):
    stop = Stop("Stop")
    for _ in range(3):
        status, cmd = board.tick(stop)
        assert status == Status.RUNNING and cmd == STOP


# -- survey and plan ------------------------------------------------------------------------

def test_survey_waits_for_consistent_frames_then_plan_writes_plan(settings, board):
    survey, plan = Survey(settings.survey), Plan(settings.planner)
    view = dict(blue=[(2.6, 0.2), (3.1, -0.6), (3.6, 0.8)], red=[(3.0, 0.1)])
    for _ in range(settings.survey.frames - 1):
        board.see(**view)
        status, cmd = board.tick(survey)
        assert status == Status.RUNNING and cmd == STOP  # standing still while looking
    board.see(**view)
    assert board.tick(survey)[0] == Status.SUCCESS
    assert board.get(K.SURVEY).counts() == (3, 1, 0)
    assert board.tick(plan)[0] == Status.SUCCESS
    written = board.get(K.PLAN)
    assert written.mode == "optimal" and sorted(written.order) == [0, 1, 2]


def test_survey_gives_up_waiting_after_max_frames(settings, board):
    survey = Survey(settings.survey)
    for k in range(settings.survey.max_frames):
        board.see(blue=[(2.0 + 0.4 * (k % 2), 0.0)])  # never the same twice
        status, _ = board.tick(survey)
    assert status == Status.SUCCESS and board.get(K.SURVEY).counts() == (1, 0, 0)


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


# -- rotate ---------------------------------------------------------------------------------

def _turn(board, rot):
    ticks = []
    while True:
        status, cmd = board.tick(rot)
        ticks.append(cmd)
        if status == Status.SUCCESS:
            return ticks


@pytest.mark.parametrize("gain", [1.0, 0.8, 1.2])
def test_rotate_ends_on_the_heading_whatever_the_drive_really_turns(b, gain):
    """Closed on Localise's heading: a drive turning 20 % less or more than calibrated
    still ends within the tolerance of the planned 45°."""
    from tests.behaviour_harness import Board
    board = Board(drive=b.drive, gains=(1.0, 1.0, gain))
    board.plan(angles=(math.radians(45), 0.0, 0.0, 0.0))
    ticks = _turn(board, RotateRoughAngle(0, b.rotate, b.drive))
    assert all(c.turn > 0 for c in ticks if c.turn != 0)  # counter-clockwise
    assert board.get(K.POSE)[2] == pytest.approx(math.radians(45),
                                                 abs=math.radians(b.rotate.tolerance_deg))
    full = math.radians(45) / (b.drive.turn_rate(b.rotate.speed) * gain) / board.dt
    assert len(ticks) <= 1.5 * full + 10  # and without dawdling


def test_rotate_adds_and_clears_heading_correction(b):
    from tests.behaviour_harness import Board
    board = Board(drive=b.drive)
    board.plan(angles=(0.0, 0.0, 0.0, 0.0))
    board.set(K.HEADING_CORRECTION, -0.3)
    rot = RotateRoughAngle(0, b.rotate, b.drive)
    status, cmd = board.tick(rot)
    assert status == Status.RUNNING and cmd.turn == -b.rotate.speed
    assert board.get(K.HEADING_CORRECTION) == 0.0
    _turn(board, rot)
    assert board.get(K.POSE)[2] == pytest.approx(-0.3, abs=math.radians(b.rotate.tolerance_deg))


def test_a_halted_rotation_resumes_where_it_stopped(b):
    from tests.behaviour_harness import Board
    board = Board(drive=b.drive)
    board.plan(angles=(math.radians(90), 0.0, 0.0, 0.0))
    rot = RotateRoughAngle(0, b.rotate, b.drive)
    for _ in range(10):
        board.tick(rot)
    rot.stop(Status.INVALID)  # the safety guard halts it
    board.now += 5.0  # paused for a while
    _turn(board, rot)
    # resumed toward the same end, not restarted with another 90°
    assert board.get(K.POSE)[2] == pytest.approx(math.radians(90),
                                                 abs=math.radians(b.rotate.tolerance_deg))
    rot.stop(Status.INVALID)
    status, cmd = board.tick(rot)  # a finished turn resumes as finished
    assert status == Status.SUCCESS and cmd.turn == 0.0


def test_rotate_home_faces_the_basket_from_the_pose_whatever_the_plan(b):
    """A ball given up or an unseen one leaves the plan's last angle wrong; the turn home
    faces the basket from where Localise puts the robot."""
    from tests.behaviour_harness import Board
    board = Board(drive=b.drive)
    board.plan(unseen=1)
    board.set(K.POSE, (2.0, 1.0, 0.0))
    _turn(board, RotateRoughAngle(HOME, b.rotate, b.drive, basket=(0.8, 0.0)))
    facing = math.atan2(0.0 - 1.0, 0.8 - 2.0)
    assert abs(wrap(board.get(K.POSE)[2] - facing)) <= math.radians(b.rotate.tolerance_deg)


def test_rotate_home_also_moves_toward_the_basket_once_it_is_not_behind(b):
    """The omnidirectional turn home: the body moves straight toward the basket while it
    turns, never backing toward it (the camera has not faced that way), and stops moving
    translate_standoff_m from it; turning on the spot when told to."""
    from tests.behaviour_harness import Board
    board = Board(drive=b.drive)
    board.plan(unseen=1)  # its ball at (2, 0) lies on the way: no move while it is there
    board.set(K.POSE, (3.0, 0.0, math.pi / 2))
    cmd = board.tick(RotateRoughAngle(HOME, b.rotate, b.drive, basket=(0.8, 0.0)))[1]
    assert cmd.turn > 0 and cmd.forward == cmd.left == 0.0
    board.set(K.TAKEN, (0, 1, 2))  # every planned ball is in
    board.set(K.TURN_DONE, ())
    board.set(K.POSE, (3.0, 0.0, 0.0))  # facing away from the basket at (0.8, 0)
    ticks = _turn(board, RotateRoughAngle(HOME, b.rotate, b.drive, basket=(0.8, 0.0)))
    assert ticks[0].forward == 0.0 and ticks[0].left == 0.0  # the basket is behind: turn only
    moving = [c for c in ticks if c.forward != 0.0 or c.left != 0.0]
    assert moving and all(c.forward >= 0.0 for c in moving)  # never backwards
    assert max(max(abs(c.forward), abs(c.left)) for c in moving) == \
        pytest.approx(b.rotate.translate_speed)
    assert board.get(K.POSE)[0] < 3.0 - 0.2  # it got nearer on the way round
    board.set(K.POSE, (0.8 + b.rotate.translate_standoff_m - 0.1, 0.0, math.pi / 2))
    board.set(K.TURN_DONE, ())
    near = _turn(board, RotateRoughAngle(HOME, b.rotate, b.drive, basket=(0.8, 0.0)))
    assert all(c.forward == 0.0 and c.left == 0.0 for c in near)  # within the standoff
    on_the_spot = dataclasses.replace(b.rotate, translate="none")
    board.set(K.POSE, (3.0, 0.0, math.pi / 2))
    board.set(K.TURN_DONE, ())
    spot = _turn(board, RotateRoughAngle(HOME, on_the_spot, b.drive, basket=(0.8, 0.0)))
    assert all(c.forward == 0.0 and c.left == 0.0 for c in spot)


def test_rotate_home_does_not_move_toward_a_red_ball_on_the_way(b):
    from tests.behaviour_harness import Board
    board = Board(drive=b.drive)
    board.plan(unseen=1)
    board.set(K.TAKEN, (0, 1, 2))
    board.set(K.POSE, (3.0, 0.0, -math.pi / 2))  # the basket to the right, a red ball too
    board.set(K.RED_MEMORY, ((0.1, -1.0),))  # robot frame: 1 m to the right, on the line
    status, cmd = board.tick(RotateRoughAngle(HOME, b.rotate, b.drive, basket=(0.8, 0.0)))
    assert status == Status.RUNNING and cmd.turn < 0 and cmd.forward == cmd.left == 0.0
    board.set(K.RED_MEMORY, ((0.1, 0.6),))  # behind its other side: free to move
    board.set(K.TURN_DONE, ())
    cmd = board.tick(RotateRoughAngle(HOME, b.rotate, b.drive, basket=(0.8, 0.0)))[1]
    assert cmd.left < 0 and cmd.turn < 0


def test_rotate_to_a_later_ball_faces_where_the_survey_saw_it(b):
    """After the first ball the robot is rarely where the plan put it: the turn faces the
    surveyed ball from the pose, and a heading correction left by a dodge is not added."""
    from tests.behaviour_harness import Board
    board = Board(drive=b.drive)
    board.plan(targets=((2.0, 0.0), (3.0, 1.0), (3.0, -1.0)), angles=(0.0, 1.2, 0.0, 0.0))
    board.set(K.HEADING_CORRECTION, 0.4)
    board.set(K.POSE, (2.2, 0.3, 0.5))
    start = (0.45, 0.0, 0.0)
    _turn(board, RotateRoughAngle(1, b.rotate, b.drive, start=start))
    facing = math.atan2(1.0 - 0.3, 3.45 - 2.2)  # the ball at (3, 1) from the start, in world
    assert abs(wrap(board.get(K.POSE)[2] - facing)) <= math.radians(b.rotate.tolerance_deg)
    assert board.get(K.HEADING_CORRECTION) == 0.0


# -- track blue -----------------------------------------------------------------------------

def test_track_blue_fails_without_a_blue_ball(b, board):
    board.plan()
    assert board.tick(TrackBlue(0, b.track, b.drive))[0] == Status.FAILURE


def test_track_blue_bands_and_speeds(b, board):
    board.plan()
    track = TrackBlue(0, b.track, b.drive)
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
    cmd = board.tick(TrackBlue(0, sideways, b.drive))[1]
    assert cmd.turn == 0.0 and cmd.left > 0


def test_track_blue_forced_push_then_collected(b, board):
    board.plan()
    track = TrackBlue(0, b.track, b.drive)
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
    distance = 0.58 - b.track.mouth_x_m + b.track.push_past_m
    speed = b.track.push_speed * b.drive.forward_full_mps  # from rest: the wheels' lag too
    assert pushes == pytest.approx((distance / speed + b.drive.response_time_s) / board.dt,
                                   abs=1.5)


def test_track_blue_push_held_back_goes_on_until_the_ball_is_in(b, board):
    """A push that the filters slow (a red ball near) ends when the ball, dead-reckoned from
    what was sent, is in, not at the time a full-speed push would take; and a push that
    never gets anywhere gives up after push_patience times that time."""
    board.plan()
    track = TrackBlue(0, b.track, b.drive)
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
    distance = 0.58 - b.track.mouth_x_m + b.track.push_past_m
    full = distance / (b.track.push_speed * b.drive.forward_full_mps) / board.dt
    assert track.status == Status.SUCCESS and ticks > 1.8 * full
    board.see(blue=[(0.58, 0.0)])
    stuck = TrackBlue(0, b.track, b.drive)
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
                                  + b.drive.response_time_s / board.dt, abs=1.5)


def test_track_blue_ball_lost_mid_track_fails_at_once(b, board):
    board.plan()
    track = TrackBlue(0, b.track, b.drive)
    board.see(blue=[(2.0, 0.0)])
    assert board.tick(track)[0] == Status.RUNNING
    board.see()  # lost at 2 m: no stale position is used
    assert board.tick(track)[0] == Status.FAILURE


def test_track_blue_takes_the_nearest_ball_in_the_corridor(b, board):
    board.plan()
    track = TrackBlue(0, b.track, b.drive)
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
    track = TrackBlue(0, b.track, b.drive)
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
    track = TrackBlue(0, b.track, b.drive)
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
    board.set(K.POSE, (3.45 - b.track.mouth_x_m - 0.02, 1.0, 0.0))  # mouth at stage 2's ball
    track = TrackBlue(0, b.track, b.drive, start)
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
    track = TrackBlue(0, b.track, b.drive)
    board.see(blue=[(0.58, 0.0)])
    while board.get(K.COLLECTED) == 0:
        status, _ = board.tick(track)
    assert status == Status.RUNNING  # one more ball to go at this stop
    board.see(blue=[(0.58, 0.0)])
    while (status := board.tick(track)[0]) == Status.RUNNING:
        pass
    assert status == Status.SUCCESS and board.get(K.COLLECTED) == 2


# -- avoid red ------------------------------------------------------------------------------

def test_avoid_red_does_not_dodge_while_not_driving_forward(b, board):
    """Turning on the spot (a search) sweeps red balls through the band: nothing to dodge."""
    avoid = avoid_red(b.avoid, b.drive, b.arena, corridor_m=b.track.corridor_m, tag="1")
    board.remember_red([(0.5, 0.0)], driving=False)
    assert board.tick(avoid)[0] == Status.FAILURE
    board.remember_red([(0.5, 0.0)])
    assert board.tick(avoid)[0] == Status.RUNNING


def test_avoid_red_idle_without_a_red_ball_in_the_band(b, board):
    avoid = avoid_red(b.avoid, b.drive, b.arena, corridor_m=b.track.corridor_m, tag="1")
    board.remember_red([(0.6, 0.35), (1.5, 0.0)])  # aside, and too far
    assert board.tick(avoid)[0] == Status.FAILURE


@pytest.mark.parametrize(("red", "profile"), [((0.45, 0.05), "near"), ((0.65, -0.05), "far")])
def test_avoid_red_dodges_away_with_its_profile(b, board, red, profile):
    avoid = avoid_red(b.avoid, b.drive, b.arena, corridor_m=b.track.corridor_m, tag="1")
    board.remember_red([red])
    status, cmd = board.tick(avoid)
    side = -1.0 if red[1] > 0 else 1.0
    # a red ball nearer than near_m in the lane: sideways only, the body never closes on it
    forward = 0.0 if profile == "near" else b.avoid.far_forward
    lateral = b.avoid.near_lateral if profile == "near" else b.avoid.far_lateral
    assert status == Status.RUNNING
    assert cmd == MotionCommand(forward=forward, left=side * lateral)


def test_a_dodge_takes_the_side_with_the_nearer_free_lane(b, board):
    """Away from the ball in the lane is left, but two more red balls wait there; the lane
    on the right is free after a short move, so the dodge goes right."""
    avoid = avoid_red(b.avoid, b.drive, b.arena, corridor_m=b.track.corridor_m, tag="1")
    board.remember_red([(0.7, -0.05), (0.8, 0.3), (0.75, 0.55)])
    assert board.tick(avoid)[1].left < 0


def test_a_dodge_never_moves_sideways_into_a_red_ball_beside_the_body(b, board):
    """The lane red ball is ahead on the right, so away is left, but a red ball stands
    beside the body's left flank: the dodge goes right, crossing ahead of nothing."""
    avoid = avoid_red(b.avoid, b.drive, b.arena, corridor_m=b.track.corridor_m, tag="1")
    board.remember_red([(0.7, -0.05), (0.05, 0.3)])
    assert board.tick(avoid)[1].left < 0


def test_boxed_in_the_dodge_backs_out(b, board):
    """Red balls beside both flanks and one in the lane: no sideways move is safe, so the
    dodge backs straight out."""
    avoid = avoid_red(b.avoid, b.drive, b.arena, corridor_m=b.track.corridor_m, tag="1")
    board.remember_red([(0.7, 0.0), (0.05, 0.3), (0.05, -0.3)])
    assert board.tick(avoid)[1] == MotionCommand(forward=-b.avoid.reverse)


def _boxed_in(b, pose, reds, blue=None):
    """A board with the robot at ``pose`` among ``reds`` (world frame), driving; ``look``
    puts the red balls where the pose now puts them, and the target in view: the blue
    ball, else the green balls."""
    board = Board(drive=b.drive)
    board.set(K.POSE, pose)
    greens = [(b.arena.green_x_m, 0.3), (b.arena.green_x_m, -0.3)]

    def look() -> tuple[tuple[float, float], ...]:
        x, y, yaw = board.get(K.POSE)
        here = tuple(to_frame(p, (x, y), yaw) for p in reds)
        board.set(K.RED_MEMORY, here)
        if blue is None:
            board.see(green=[to_frame(p, (x, y), yaw) for p in greens])
        else:
            board.see(blue=[to_frame(blue, (x, y), yaw)])
        return here

    look()
    board.set(K.SENT, MotionCommand(forward=0.5))
    return board, look


def _detour_clears(b, board, look, avoid) -> None:
    """The dodge is on a planned way; it leaves the lane free, the body clear of every
    red ball all along."""
    from corral.behaviours.algorithms.lanes import lane_free
    from corral.perception.geometry import nearest_on_box
    hl, hw = b.arena.body_length_m / 2, b.arena.body_width_m / 2
    status, cmd = board.tick(avoid)
    assert status == Status.RUNNING and "detour" in avoid.tip().feedback_message
    closest = math.inf
    for _ in range(300):
        here = look()
        closest = min([closest, *(math.dist(p, nearest_on_box(p, hl, hw)) for p in here)])
        if lane_free(here, b.avoid):
            break
        board.tick(avoid)
    assert lane_free(look(), b.avoid)
    assert closest >= b.avoid.keep_off_m


def test_boxed_in_on_the_way_home_the_dodge_takes_a_way_round(b):
    """The red balls of a run that backed out and drove back in for a minute on its way
    home: one in the lane ahead, one beside each flank. With the green balls in view the
    dodge plans a way to the basket instead."""
    board, look = _boxed_in(b, (4.16, 0.67, math.radians(192.0)),
                            [(3.377, 0.302), (3.868, 0.907), (4.07, -0.011)])
    avoid = avoid_red(b.avoid, b.drive, b.arena, corridor_m=b.track.corridor_m, tag="home",
                      goal_reach_m=b.align.handoff_m)
    _detour_clears(b, board, look, avoid)


def test_boxed_in_again_on_the_way_to_a_ball_the_dodge_takes_a_way_round(b):
    """A red ball in the lane just before the blue one, one beside each flank: the first
    dodge backs out (that usually does, and detours there drove at the ball with the red
    still in the lane); boxed in again right after, it plans a way round."""
    start = (2.5, 0.0, 0.0)
    board, look = _boxed_in(b, start, [(3.3, -0.04), (2.57, 0.33), (2.63, -0.57)],
                            blue=(4.03, -0.02))
    avoid = avoid_red(b.avoid, b.drive, b.arena, corridor_m=b.track.corridor_m, tag="1")
    status, cmd = board.tick(avoid)
    assert status == Status.RUNNING and cmd == MotionCommand(forward=-b.avoid.reverse)
    while status == Status.RUNNING:  # backs out, then turns back
        look()
        status, cmd = board.tick(avoid)
    board.set(K.POSE, start)  # driven back in
    look()
    board.set(K.SENT, MotionCommand(forward=0.5))
    _detour_clears(b, board, look, avoid)


def test_keep_off_red_takes_out_only_the_motion_toward_a_ball_beside_the_body(b):
    from corral.behaviours.filters import KeepOffRed
    keep = KeepOffRed(b.avoid, b.arena)
    beside = {K.RED_MEMORY: ((0.0, b.arena.body_width_m / 2 + 0.05),)}  # at the left flank
    out = keep(MotionCommand(forward=0.6, left=0.4, turn=0.2), beside)
    assert out == MotionCommand(forward=0.6, left=0.0, turn=0.2)  # forward and turn stay
    assert keep(MotionCommand(left=-0.4), beside) == MotionCommand(left=-0.4)  # away: kept
    far = {K.RED_MEMORY: ((0.0, b.arena.body_width_m / 2 + b.avoid.keep_off_m + 0.01),)}
    assert keep(MotionCommand(left=0.4), far) == MotionCommand(left=0.4)


def test_avoid_red_turns_back_and_records_the_correction(b, board):
    avoid = avoid_red(b.avoid, b.drive, b.arena, corridor_m=b.track.corridor_m, tag="1")
    board.remember_red([(0.6, 0.05)])
    board.see(blue=[(2.0, 0.0)])
    assert board.tick(avoid)[1].left < 0  # dodging right
    board.remember_red([(0.5, 0.35)])  # now clear of it
    board.see(blue=[(2.0, 0.25)])  # the target is off to the left
    status, cmd = board.tick(avoid)
    assert status == Status.RUNNING and cmd.turn == b.avoid.turn_speed
    turns = 1
    board.see(blue=[(2.0, 0.2)])
    board.tick(avoid)
    turns += 1
    board.see(blue=[(2.0, 0.0)])  # facing it
    assert board.tick(avoid)[0] == Status.FAILURE
    turned = turns * b.drive.turn_rate(b.avoid.turn_speed) * board.dt
    assert board.get(K.HEADING_CORRECTION) == pytest.approx(-turned)


def test_a_dodge_soon_after_one_that_cleared_goes_the_same_way(b, board):
    """Dodged right and turned back to the target, the red ball is in the lane again, now a
    little to the right: the next dodge goes right again (left would be nearer, and undo
    the first)."""
    avoid = avoid_red(b.avoid, b.drive, b.arena, corridor_m=b.track.corridor_m, tag="1")
    board.remember_red([(0.6, 0.05)])
    board.see(blue=[(2.0, 0.0)])
    assert board.tick(avoid)[1].left < 0  # dodging right: away from the ball
    board.remember_red([(0.5, 0.35)])  # clear of it
    board.see(blue=[(2.0, 0.0)])  # facing the target: no turn back
    assert board.tick(avoid)[0] == Status.FAILURE
    board.remember_red([(0.6, -0.05)])  # in the lane again, a little right
    assert board.tick(avoid)[1].left < 0  # right again
    later = avoid_red(b.avoid, b.drive, b.arena, corridor_m=b.track.corridor_m, tag="2")
    board.remember_red([(0.6, -0.05)])
    assert board.tick(later)[1].left > 0  # without the first dodge: away, to the left


def test_red_appearing_mid_dodge_keeps_the_dodge_going(b, board):
    avoid = avoid_red(b.avoid, b.drive, b.arena, corridor_m=b.track.corridor_m, tag="1")
    board.remember_red([(0.6, 0.05)])
    board.tick(avoid)
    board.remember_red([(0.5, 0.35), (0.55, -0.12)])  # a second red ball, nearer the path
    status, cmd = board.tick(avoid)
    assert status == Status.RUNNING and cmd.left != 0


def test_avoid_red_dodges_the_other_way_when_a_red_ball_waits_there(b, board):
    avoid = avoid_red(b.avoid, b.drive, b.arena, corridor_m=b.track.corridor_m, tag="1")
    board.remember_red([(0.6, 0.05), (0.2, -0.4)])  # away is right, but a ball is there
    assert board.tick(avoid)[1].left > 0


def test_red_in_path_is_a_condition(b, board):
    """SUCCESS or FAILURE on every tick, never RUNNING: the dodge is the action's."""
    red_in_path = RedInPath(b.avoid, "Red in path?")
    for red, driving, expected in [([(0.5, 0.0)], True, Status.SUCCESS),
                                   ([(0.5, 0.0)], False, Status.FAILURE),
                                   ([(0.5, 0.4)], True, Status.FAILURE)]:
        board.remember_red(red, driving)
        assert board.tick(red_in_path)[0] == expected


def test_on_the_way_home_a_red_ball_beyond_the_green_balls_is_not_in_the_path(b, board):
    """The basket wall stands just behind the green balls: a red blob beyond them is over
    the wall, and no dodge starts; a red ball in front of them does start one."""
    red_in_path = RedInPath(b.avoid, "Red in path home?", None, goal=True)
    board.see(green=[(0.65, 0.3), (0.65, -0.3)])
    board.remember_red([(0.72, 0.0)], True)
    assert board.tick(red_in_path)[0] == Status.FAILURE
    board.see(green=[(0.65, 0.3), (0.65, -0.3)])
    board.remember_red([(0.55, 0.0)], True)
    assert board.tick(red_in_path)[0] == Status.SUCCESS


def test_a_red_ball_beyond_the_tracked_blue_one_is_not_in_the_path(b, board):
    """The push stops just past the blue ball: a red ball 0.3 m beyond it does not start a
    dodge that would only turn the robot away from its ball; one in front of it does."""
    red_in_path = RedInPath(b.avoid, "Red in path?", b.track.corridor_m)
    board.see(blue=[(0.45, 0.0)])
    board.remember_red([(0.45 + b.avoid.past_target_m + 0.1, 0.05)], True)
    assert board.tick(red_in_path)[0] == Status.FAILURE
    board.see(blue=[(0.8, 0.0)])
    board.remember_red([(0.6, 0.05)], True)
    assert board.tick(red_in_path)[0] == Status.SUCCESS


def test_a_turn_back_halted_then_restarted_is_recorded_once(b, board):
    avoid = avoid_red(b.avoid, b.drive, b.arena, corridor_m=b.track.corridor_m, tag="1")
    board.remember_red([(0.6, 0.05)])
    board.see(blue=[(2.0, 0.0)])
    board.tick(avoid)  # dodging
    board.remember_red([(0.5, 0.35)])
    board.see(blue=[(2.0, 0.25)])
    board.tick(avoid)  # turning back
    board.tick(avoid)
    avoid.stop(Status.INVALID)  # the safety guard halts the run
    recorded = board.get(K.HEADING_CORRECTION)
    assert recorded == pytest.approx(-b.drive.turn_rate(b.avoid.turn_speed) * board.dt)
    board.remember_red([(1.5, 0.0)])  # resumed with nothing in the path
    assert board.tick(avoid)[0] == Status.FAILURE
    avoid.stop(Status.INVALID)
    assert board.get(K.HEADING_CORRECTION) == recorded


def test_no_dodge_during_the_forced_push(b, board):
    avoid = avoid_red(b.avoid, b.drive, b.arena, corridor_m=b.track.corridor_m, tag="1")
    board.remember_red([(0.6, 0.0)])
    board.set(K.PUSHING, True)
    assert board.tick(avoid)[0] == Status.FAILURE


# -- red memory -----------------------------------------------------------------------------

def test_red_memory_keeps_a_ball_that_left_the_view_where_the_pose_puts_it(b, board):
    """Kept in the world frame: as the corrected pose moves and turns, the ball stays put
    in the arena (a memory moved by the commands alone once drifted 0.2 m off a red ball
    in the blind zone while the pose, corrected by landmarks, stayed right)."""
    memory = RememberRed(b.memory)
    board.set(K.POSE, (1.0, 0.0, 0.0))
    board.see(red=[(0.72, 0.1)], frame=1)  # last seen just before the blind zone
    board.tick(memory)
    board.see(frame=2)  # it is now too near to be seen
    board.set(K.POSE, (1.3, 0.05, math.radians(30.0)))
    board.tick(memory)
    (x, y), = board.get(K.RED_MEMORY)
    ex, ey = to_frame((1.72, 0.1), (1.3, 0.05), math.radians(30.0))
    assert x == pytest.approx(ex) and y == pytest.approx(ey)


@pytest.mark.parametrize("frames", [2, 5])
def test_red_memory_forgets_a_ball_seen_in_too_few_frames(b, board, frames):
    """Seen in two frames just before the blind zone, then never again: a false blob (one
    such held the robot off the basket for 90 s), forgotten ``doubt_s`` later. Seen in
    ``trust_frames`` frames, it is a ball, and stays."""
    memory = RememberRed(b.memory)
    board.set(K.POSE, (1.0, 0.0, 0.0))
    for frame in range(frames):
        board.see(red=[(0.80, 0.1)], frame=frame)
        board.tick(memory)
    board.set(K.POSE, (1.2, 0.0, 0.0))  # now too near to be seen
    frame, until = frames, board.now + b.memory.doubt_s + 0.1
    while board.now < until:
        board.see(frame=frame)
        board.tick(memory)
        frame += 1
    assert len(board.get(K.RED_MEMORY)) == (frames >= b.memory.trust_frames)


def test_red_memory_drops_a_ball_the_camera_should_see_but_does_not(b, board):
    memory = RememberRed(b.memory)
    board.see(red=[(1.5, 0.0)], frame=1)
    board.tick(memory)
    assert board.get(K.RED_MEMORY) == ((1.5, 0.0),)
    board.see(frame=2)  # in full view, and not there: a false blob, or a ball that rolled away
    board.tick(memory)
    assert board.get(K.RED_MEMORY) == ()


# -- search ---------------------------------------------------------------------------------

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


def test_back_off_steps_away_from_a_ball_too_near_to_be_seen(b):
    """Stage 2's ball is believed half a metre ahead, under the camera's view: BackOff
    reverses straight away from it until it is back_within_m away, then hands over."""
    from corral.behaviours.back_off import BackOff
    from tests.behaviour_harness import Board
    board = Board(drive=b.drive)
    board.plan(targets=((2.0, 0.0), (3.0, 1.0), (3.0, -1.0)))
    board.set(K.POSE, (2.95, 1.0, 0.0))  # the ball at (3.45, 1.0): 0.5 m straight ahead
    back = BackOff(1, b.search, (0.45, 0.0, 0.0))
    status, cmd = board.tick(back)
    assert status == Status.RUNNING and cmd.forward == pytest.approx(-b.search.back_speed)
    assert cmd.left == pytest.approx(0.0)
    while status == Status.RUNNING:
        status, cmd = board.tick(back)
    assert status == Status.FAILURE and cmd == STOP
    assert 3.45 - board.get(K.POSE)[0] == pytest.approx(b.search.back_within_m, abs=0.02)


def test_back_off_gives_up_when_the_robot_does_not_get_away(b, board):
    """A wall behind (the pose does not move): after back_max_s the search takes over."""
    from corral.behaviours.back_off import BackOff
    board.plan(targets=((2.0, 0.0), (3.0, 1.0), (3.0, -1.0)))
    board.set(K.POSE, (2.95, 1.0, 0.0))
    back = BackOff(1, b.search, (0.45, 0.0, 0.0))
    ticks = 0
    while board.tick(back)[0] == Status.RUNNING:
        ticks += 1
    assert ticks * board.dt == pytest.approx(b.search.back_max_s, abs=2 * board.dt)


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


# -- align to goal --------------------------------------------------------------------------

def test_align_fails_without_green(b, board):
    assert board.tick(AlignToGoal(b.align, b.drive, b.arena))[0] == Status.FAILURE


def test_align_far_heads_for_the_farther_green_ball(b, board):
    align = AlignToGoal(b.align, b.drive, b.arena)
    board.see(green=[(2.0, 0.5), (2.4, -0.2)])
    cmd = board.tick(align)[1]
    assert cmd.forward == b.align.far_speed and cmd.turn < 0  # toward the right-hand one


def test_align_squares_up_and_centres(b, board):
    align = AlignToGoal(b.align, b.drive, b.arena)
    board.see(green=[(1.0, 0.4), (0.9, -0.2)])  # left ball farther, middle to the left
    cmd = board.tick(align)[1]
    assert cmd.turn < 0 and cmd.left > 0


def test_align_final_approach_to_the_basket(b, board):
    align = AlignToGoal(b.align, b.drive, b.arena)
    board.see(green=[(0.7, 0.3), (0.7, -0.3)])  # square, centred, close
    status, cmd = board.tick(align)
    assert status == Status.RUNNING and cmd == MotionCommand(forward=b.align.approach_speed)
    board.see()  # the green balls have left the image: the approach is open loop
    ticks = 1
    while (status := board.tick(align)[0]) == Status.RUNNING:
        ticks += 1
    assert status == Status.SUCCESS
    speed = b.align.approach_speed * b.drive.forward_full_mps
    run_on = b.drive.response_time_s  # the wheels run on after the stop
    assert ticks == pytest.approx(((0.7 - b.align.final_range_m) / speed - run_on) / board.dt,
                                  abs=1.01)


def test_align_final_approach_is_timed_from_the_green_balls_while_they_are_seen(b, board):
    """A drive faster than its calibration: the green balls come nearer than the timer
    expects; the approach stops by what is seen, not by the time set at the hand-off."""
    align = AlignToGoal(b.align, b.drive, b.arena)
    board.see(green=[(0.7, 0.3), (0.7, -0.3)])
    board.tick(align)
    board.see(green=[(0.5, 0.3), (0.5, -0.3)])  # 0.2 m nearer, one tick later
    status, ticks = board.tick(align)[0], 1
    board.see()
    while (status := board.tick(align)[0]) == Status.RUNNING:
        ticks += 1
    assert status == Status.SUCCESS
    speed = b.align.approach_speed * b.drive.forward_full_mps
    assert ticks == pytest.approx(((0.5 - b.align.final_range_m) / speed
                                   - b.drive.response_time_s) / board.dt, abs=1.01)


def test_align_with_one_green_ball_aims_beside_it(b, board):
    align = AlignToGoal(b.align, b.drive, b.arena)
    board.see(green=[(1.0, 0.6)])  # the right-hand ball is out of view
    cmd = board.tick(align)[1]
    assert cmd.forward > 0 and cmd.turn > 0  # toward the basket's middle, 0.3 m right of it
    board.see(green=[(1.0, 0.1)])
    assert board.tick(align)[1].turn < 0


# -- release --------------------------------------------------------------------------------

def test_the_final_approach_lifts_the_module_for_its_last_seconds(b, board):
    slower = dataclasses.replace(b.align, approach_speed=0.5)  # longer than the lift's lead
    align = AlignToGoal(slower, b.drive, b.arena)
    board.see(green=[(0.7, 0.3), (0.7, -0.3)])
    board.tick(align)
    board.see()
    cmds = []
    while (status := board.tick(align))[0] == Status.RUNNING:
        cmds.append(status[1])
    lifted = [c for c in cmds if c.lift == 1.0]
    assert lifted and cmds[-1].lift == 1.0 and cmds[0].lift == 0.0
    assert len(lifted) == pytest.approx(b.align.lift_before_s / board.dt, abs=1.5)
    assert board.get(K.LIFTED_AT) == pytest.approx(board.now - (len(lifted) + 1) * board.dt,
                                                   abs=1.01 * board.dt)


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


# -- walls ----------------------------------------------------------------------------------

def _localise(b):
    from corral.behaviours.localise import Localise
    return Localise(b.localise, b.arena, b.drive)


def _seen_from(pose, world_balls, frame):
    """What a perfect camera at the true ``pose`` reports of ``world_balls`` (colour, x, y)."""
    from corral.perception.geometry import to_frame
    from corral.perception.observation import Ball, Observation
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
    for k in range(12):
        board.set(K.OBSERVATION, _seen_from(truth, greens, k))
        board.tick(loc)
        errors.append(_error(board.get(K.POSE), truth))
    assert errors[0][0] < 0.45
    assert errors[-1][0] < 0.02 and errors[-1][1] < math.radians(1)
    assert all(a[0] >= c[0] - 1e-9 for a, c in zip(errors, errors[1:], strict=False))


def test_far_green_balls_correct_the_pose_less_than_near_ones(b, board):
    """Two balls 0.6 m apart fix the heading poorly from 4 m, and the position inherits
    range × that error: the same offset is corrected in smaller steps from afar."""
    greens = [("green", b.arena.green_x_m, y) for y in (0.30, -0.30)]
    steps = {}
    for x in (1.2, 4.0):
        loc = _localise(b)
        truth = (x, 0.0, math.pi)
        board.set(K.POSE, (x + 0.1, 0.0, math.pi))
        board.set(K.OBSERVATION, _seen_from(truth, greens, 1))
        board.tick(loc)
        steps[x] = 0.1 - _error(board.get(K.POSE), truth)[0]
    far = min(math.hypot(x, 0.3) for x in (4.0 - b.arena.green_x_m,))
    ratio = (b.localise.full_gain_range_m / far) ** 2
    assert steps[1.2] == pytest.approx(0.1 * b.localise.pair_gain, rel=0.05)
    assert steps[4.0] == pytest.approx(steps[1.2] * ratio, rel=0.05)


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
    from tests.behaviour_harness import Board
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


def test_keep_off_walls_takes_out_motion_toward_a_near_wall(b):
    from corral.behaviours.filters import KeepOffWalls
    keep = KeepOffWalls(b.arena, b.drive)
    pose = (2.5, b.arena.width_m / 2 - b.arena.body_width_m / 2 - 0.02, 0.0)
    cmd = keep(MotionCommand(forward=0.4, left=0.5, turn=0.1), {K.POSE: pose})
    assert cmd.forward == pytest.approx(0.4) and cmd.turn == 0.1
    assert cmd.left == pytest.approx(-b.arena.push_off)  # no longer toward it: eased away


def test_keep_off_walls_leaves_room_for_the_run_on_at_speed(b):
    """Outside the margin, but nearer than the body runs on at full speed toward the wall:
    the motion toward it goes (no easing away: it is not inside the margin); at a crawl,
    it stays."""
    from corral.behaviours.filters import KeepOffWalls
    keep = KeepOffWalls(b.arena, b.drive)
    run_on = b.drive.lateral_full_mps * (b.drive.response_time_s + b.arena.run_on_s)
    gap = b.arena.wall_margin_m + run_on / 2
    pose = (2.5, b.arena.width_m / 2 - b.arena.body_width_m / 2 - gap, 0.0)
    fast = keep(MotionCommand(forward=0.5, left=1.0), {K.POSE: pose})
    assert fast.left == pytest.approx(0.0) and fast.forward == pytest.approx(0.5)
    slow = MotionCommand(forward=0.5, left=0.1)
    assert keep(slow, {K.POSE: pose}) is slow
    away = MotionCommand(forward=0.5, left=-1.0)
    assert keep(away, {K.POSE: pose}) is away


def test_keep_off_walls_trusts_a_ball_seen_beyond_the_believed_wall(b, board):
    """The pose says a wall is just to the left, but a green ball stands 1 m to the left:
    the pose is wrong, and the motion toward the goal the camera shows is left in."""
    from corral.behaviours.filters import KeepOffWalls
    keep = KeepOffWalls(b.arena, b.drive)
    pose = (2.5, b.arena.width_m / 2 - b.arena.body_width_m / 2 - 0.02, 0.0)
    cmd = MotionCommand(forward=0.1, left=0.5)
    board.see(green=[(0.3, 1.0)])
    assert keep(cmd, {K.POSE: pose, K.OBSERVATION: board.get(K.OBSERVATION)}) is cmd
    board.see(green=[(0.3, -1.0)])  # on the other side: the wall may well be there
    assert keep(cmd, {K.POSE: pose, K.OBSERVATION: board.get(K.OBSERVATION)}).left < 0


def test_keep_off_walls_leaves_commands_alone_in_the_open(b):
    from corral.behaviours.filters import KeepOffWalls
    keep = KeepOffWalls(b.arena, b.drive)
    cmd = MotionCommand(forward=0.6, left=-0.3)
    assert keep(cmd, {K.POSE: (2.5, 0.0, 1.0)}) is cmd


# -- unstick --------------------------------------------------------------------------------

def _unstick(b, index):
    from corral.behaviours.unstick import Unstick
    return Unstick(b.progress, tag="1", index=index, drive=b.drive, arena=b.arena,
                   clear_m=b.avoid.keep_off_m)


def test_unstick_waits_while_the_pose_follows_the_wanted_motion(b):
    from tests.behaviour_harness import Board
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
