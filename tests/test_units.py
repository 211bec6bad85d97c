"""Each behaviour, command filter and pure function the mission tests only inside a subtree,
tested on its own: a blackboard the test writes (tests/behaviour_harness.py), a clock it
moves, and the one behaviour ticked."""

from __future__ import annotations

import math

import numpy as np
import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.algorithms.fixes import GainLearner, fit_pose
from corral.behaviours.algorithms.lanes import LEFT, RIGHT, SHUT, choose_side, detour, lane_dodge
from corral.behaviours.align_goal import AtBasket
from corral.behaviours.avoid_red import TurnBack
from corral.behaviours.dodge import (
    BackOut,
    Detour,
    DetourAllowed,
    DodgeMemory,
    LaneDodge,
    SideOpen,
)
from corral.behaviours.filters import KeepOffRed, SlowNearRed
from corral.behaviours.memory import RememberRed
from corral.perception.geometry import Pose2, from_frame, to_frame
from corral.transport.codec import MotionCommand
from tests.behaviour_harness import Board

INF = {LEFT: math.inf, RIGHT: math.inf}


# -- the pure lane geometry -----------------------------------------------------------------

@pytest.mark.parametrize(("reds", "red", "blocked", "keep", "side"), [
    ([(0.7, 0.05)], (0.7, 0.05), None, None, RIGHT),   # away from a ball on the left
    ([(0.7, -0.05)], (0.7, -0.05), None, None, LEFT),  # ... and from one on the right
    ([(0.7, 0.05)], (0.7, 0.05), RIGHT, None, LEFT),   # the side that did not clear is shut
    ([(0.7, 0.05)], (0.7, 0.05), None, LEFT, LEFT),    # a dodge just done keeps its side
    ([(0.7, 0.0), (0.05, 0.3), (0.05, -0.3)], (0.7, 0.0), None, None, SHUT),  # boxed in
])
def test_choose_side_table(b, reds, red, blocked, keep, side):
    assert choose_side(tuple(reds), red, b.avoid, INF, blocked, keep) == side


def test_choose_side_shuts_a_side_the_walls_leave_no_room_on(b):
    reds = ((0.7, 0.05),)  # away is right, but the right wall is 5 cm off
    assert choose_side(reds, reds[0], b.avoid, {LEFT: math.inf, RIGHT: 0.05}, None) == LEFT


@pytest.mark.parametrize(("red", "profile"), [((0.45, 0.0), "near"), ((0.7, 0.0), "far")])
def test_lane_dodge_picks_the_profile_by_the_ball_s_range(b, red, profile):
    side, (forward, lateral) = lane_dodge((red,), b.avoid, b.arena, None, None, None)
    avoid = b.avoid
    want = (avoid.near_forward, avoid.near_lateral) if profile == "near" else \
        (avoid.far_forward, avoid.far_lateral)
    assert side in (LEFT, RIGHT) and (forward, lateral) == want


def test_lane_dodge_reads_the_walls_from_the_pose(b):
    """The body hugs the left wall: only right is open, whichever side the ball is on."""
    arena = b.arena
    y = arena.width_m / 2 - arena.body_width_m / 2 - arena.wall_margin_m
    side, _ = lane_dodge(((0.7, -0.05),), b.avoid, arena, Pose2(2.5, y, 0.0), None, None)
    assert side == RIGHT


def test_detour_finds_a_corner_clear_of_every_red_ball(b):
    reds = ((0.7, 0.0), (0.05, 0.3), (0.05, -0.3))
    corner = detour(reds, (2.0, 0.0), 0.45, b.avoid, b.arena, Pose2(2.0, 0.0, 0.0))
    assert corner is not None and math.hypot(*corner) > 0.0
    for px, py in reds:  # the corner keeps the detour's box around each ball
        assert abs(corner[0] - px) >= b.avoid.detour_ahead_m - 1e-9 or \
            abs(corner[1] - py) >= b.avoid.detour_lateral_m - 1e-9


def test_detour_is_none_when_the_walls_close_every_way(b):
    arena = b.arena  # in the corner by the basket wall, facing it, balls all round
    pose = Pose2(arena.body_length_m / 2 + arena.wall_margin_m + 0.01,
                 arena.width_m / 2 - arena.body_width_m / 2 - arena.wall_margin_m, math.pi)
    reds = ((0.45, 0.0), (0.0, -0.35), (-0.45, 0.0))
    assert detour(reds, (3.0, -1.0), 0.45, b.avoid, arena, pose) is None


# -- the dodge's strategies, each alone -----------------------------------------------------

def test_side_open_is_a_condition_of_the_lane_dodge(b, board):
    side_open = SideOpen(b.avoid, b.arena, "1")
    board.remember_red([(0.7, 0.05)])
    assert board.tick(side_open)[0] == Status.SUCCESS and board.get(K.COMMAND) is None
    board.remember_red([(0.7, 0.0), (0.05, 0.3), (0.05, -0.3)])
    assert board.tick(side_open)[0] == Status.FAILURE
    assert side_open.feedback_message == "boxed in"


def test_lane_dodge_drives_to_the_free_lane_and_remembers_the_side(b, board):
    dodge = LaneDodge(b.avoid, b.arena, "1")
    board.remember_red([(0.7, 0.05)])
    status, cmd = board.tick(dodge)
    assert status == Status.RUNNING and cmd.left == -b.avoid.far_lateral
    board.remember_red([(0.7, 0.35)])  # the body moved right: the lane is free
    assert board.tick(dodge)[0] == Status.SUCCESS
    memory = board.get(K.DODGES)["1"]
    assert memory.cleared[0] == RIGHT and memory.blocked is None and not memory.backed_out


def test_lane_dodge_out_of_time_shuts_its_side_for_the_next(b, board):
    dodge = LaneDodge(b.avoid, b.arena, "1")
    board.remember_red([(0.7, 0.05)])
    status = board.tick(dodge)[0]
    while status == Status.RUNNING:  # the ball never leaves the lane
        status = board.tick(dodge)[0]
    assert board.now >= b.avoid.max_dodge_s
    assert board.get(K.DODGES)["1"].blocked == RIGHT
    assert board.tick(SideOpen(b.avoid, b.arena, "1"))[0] == Status.SUCCESS  # left is open


def test_detour_allowed_home_always_toward_a_ball_after_backing_out(b, board):
    toward_ball = DetourAllowed(b.avoid, b.arena, "1", goal=False)
    assert board.tick(toward_ball)[0] == Status.FAILURE
    board.set(K.DODGES, {"1": DodgeMemory(backed_out=True)})
    assert board.tick(toward_ball)[0] == Status.SUCCESS
    assert board.tick(DetourAllowed(b.avoid, b.arena, "home", goal=True))[0] == Status.SUCCESS


def test_detour_fails_at_once_with_no_way_round(b, board):
    detour_step = Detour(b.avoid, b.drive, b.arena, b.track.corridor_m, None, "1")
    board.remember_red([(0.7, 0.0)])  # no blue ball in view: nowhere to plan to
    assert board.tick(detour_step) == (Status.FAILURE, MotionCommand())
    assert board.get(K.DODGES)["1"].backed_out  # the next boxed-in dodge may detour


def test_detour_drives_at_its_heading_toward_the_corner(b):
    board = Board(drive=b.drive)
    board.set(K.POSE, (2.0, 0.0, 0.0))
    board.see(blue=[(1.5, 0.0)])
    board.remember_red([(0.7, 0.0), (0.05, 0.3), (0.05, -0.3)])
    detour_step = Detour(b.avoid, b.drive, b.arena, b.track.corridor_m, None, "1")
    status, cmd = board.tick(detour_step)
    forward, left = b.drive.toward(*detour_step.move, b.avoid.detour_speed)
    assert status == Status.RUNNING and cmd == MotionCommand(forward=forward, left=left)
    assert math.hypot(*detour_step.move) > 0.0
    assert detour_step.feedback_message.startswith("detour to")
    assert not board.get(K.DODGES)["1"].backed_out


def test_back_out_reverses_until_the_lane_is_free(b, board):
    back = BackOut(b.avoid, b.arena, "1")
    board.remember_red([(0.3, 0.0)])
    assert board.tick(back) == (Status.RUNNING, MotionCommand(forward=-b.avoid.reverse))
    assert board.get(K.DODGES)["1"].backed_out
    board.remember_red([(0.3, 0.4)])
    assert board.tick(back)[0] == Status.SUCCESS and board.get(K.DODGES)["1"].cleared is None


def test_back_out_gives_up_after_its_time(b, board):
    back = BackOut(b.avoid, b.arena, "1")
    board.remember_red([(0.3, 0.0)])
    status = board.tick(back)[0]
    while status == Status.RUNNING:
        status = board.tick(back)[0]
    assert b.avoid.max_reverse_s <= board.now <= b.avoid.max_reverse_s + 2 * board.dt


def test_turn_back_turns_to_the_target_and_records_the_turn(b, board):
    turn = TurnBack(b.avoid, b.drive, b.track.corridor_m, goal=False, name="Turn back 1")
    board.see(blue=[(1.0, 0.5)])  # to the left
    status, cmd = board.tick(turn)
    assert status == Status.RUNNING and cmd.turn == b.avoid.turn_speed
    board.see(blue=[(1.1, 0.0)])  # faced
    assert board.tick(turn)[0] == Status.SUCCESS
    turned = b.drive.turn_rate(b.avoid.turn_speed) * board.dt
    assert board.get(K.HEADING_CORRECTION) == pytest.approx(-turned)


def test_turn_back_does_not_turn_with_a_red_ball_by_the_corners(b, board):
    turn = TurnBack(b.avoid, b.drive, b.track.corridor_m, goal=False, name="Turn back 1")
    board.see(blue=[(1.0, 0.5)])
    board.set(K.RED_MEMORY, ((0.2, 0.2),))
    assert board.tick(turn) == (Status.SUCCESS, MotionCommand())


# -- conditions and filters -----------------------------------------------------------------

def test_at_basket_once_the_final_approach_is_driven(board):
    at_basket = AtBasket()
    for left, status in ((None, Status.FAILURE), (0.4, Status.FAILURE), (0.0, Status.SUCCESS)):
        board.set(K.FINAL_LEFT, left)
        assert board.tick(at_basket) == (status, MotionCommand())


@pytest.mark.parametrize(("red", "capped"), [
    ((1.0, 0.1), True),    # ahead, near the path: capped
    ((1.0, 0.5), False),   # beside the path
    ((2.0, 0.0), False),   # too far ahead yet
])
def test_slow_near_red_caps_forward_speed_near_a_red_ball_ahead(b, red, capped):
    slow = SlowNearRed(b.avoid)
    fast = MotionCommand(forward=0.9, left=0.1)
    out = slow(fast, {K.RED_MEMORY: (red,)})
    assert out == (MotionCommand(forward=b.avoid.slow_forward, left=0.1) if capped else fast)
    slower = MotionCommand(forward=b.avoid.slow_forward / 2)
    assert slow(slower, {K.RED_MEMORY: (red,)}) == slower  # never speeds anything up


def test_keep_off_red_leaves_turns_and_balls_inside_the_body_alone(b):
    """What its docstring says it does not do, it does not: turns pass, and a ball whose
    centre is inside the body box is skipped; the distance is to the centre."""
    keep = KeepOffRed(b.avoid, b.arena)
    beside = (b.arena.body_length_m / 2 + b.avoid.keep_off_m - 0.01, 0.0)  # 1 cm inside
    turn_and_go = MotionCommand(forward=0.5, turn=0.4)
    assert keep(turn_and_go, {K.RED_MEMORY: (beside,)}) == MotionCommand(turn=0.4)
    assert keep(turn_and_go, {K.RED_MEMORY: ((0.1, 0.0),)}) == turn_and_go  # inside the box
    just_out = (b.arena.body_length_m / 2 + b.avoid.keep_off_m + 0.01, 0.0)
    assert keep(turn_and_go, {K.RED_MEMORY: (just_out,)}) == turn_and_go


# -- the red memory before and after its doubt time -----------------------------------------

def test_red_memory_keeps_a_doubtful_ball_until_its_doubt_time_then_forgets_it(b, board):
    memory = RememberRed(b.memory)
    board.set(K.POSE, (1.0, 0.0, 0.0))
    for frame in range(2):  # two frames: fewer than trust_frames
        board.see(red=[(0.80, 0.1)], frame=frame)
        board.tick(memory)
    last_seen = board.now - board.dt
    board.set(K.POSE, (1.2, 0.0, 0.0))  # now in the blind zone
    frame, kept = 2, []
    while board.now < last_seen + b.memory.doubt_s + 0.2:
        board.see(frame=frame)
        board.tick(memory)
        kept.append((board.now - board.dt - last_seen, len(board.get(K.RED_MEMORY))))
        frame += 1
    assert all(n == 1 for age, n in kept if age < b.memory.doubt_s - 1e-6)
    assert all(n == 0 for age, n in kept if age > b.memory.doubt_s + 1e-6)


# -- localisation's pure parts --------------------------------------------------------------

def test_fit_pose_recovers_a_known_pose_from_spread_landmarks():
    truth = Pose2(1.2, -0.4, 0.3)
    world = [(2.0, 0.5), (3.0, -1.0), (1.5, 1.2)]
    pairs = [(to_frame(q, truth.xy, truth.yaw), q, 1.0) for q in world]
    fit = fit_pose(pairs, yaw=0.0, min_spread_m=0.3)
    assert fit == pytest.approx(truth, abs=1e-9)


def test_fit_pose_keeps_the_heading_with_landmarks_too_close_together():
    truth = Pose2(1.0, 0.0, 0.2)
    world = [(2.0, 0.0), (2.05, 0.0)]
    pairs = [(to_frame(q, truth.xy, truth.yaw), q, 1.0) for q in world]
    fit = fit_pose(pairs, yaw=0.2, min_spread_m=0.3)
    assert fit.yaw == 0.2 and fit.xy == pytest.approx(truth.xy, abs=1e-9)


def test_gain_learner_learns_a_turn_gain_from_two_good_fixes(settings):
    localise = settings.behaviours.localise
    learner = GainLearner(localise)
    learner.good_fix(Pose2(1.0, 0.0, 0.0))
    yaw, true_gain = 0.0, 1.2
    for _ in range(100):  # 90° commanded at gain 1, in place
        learner.step(0.0, 0.0, math.radians(0.9), yaw, 0.0)
        yaw += true_gain * math.radians(0.9)
    learner.good_fix(Pose2(1.0, 0.0, yaw))
    assert learner.gains[2] == pytest.approx(true_gain, rel=1e-6)
    assert learner.gains[:2] == (1.0, 1.0)  # no travel: nothing learned of the others


def test_gain_learner_learns_the_forward_gain_from_travel(settings):
    learner = GainLearner(settings.behaviours.localise)
    learner.good_fix(Pose2(1.0, 0.0, 0.0))
    for _ in range(10):
        learner.step(0.1, 0.0, 0.0, 0.0, 0.2)  # 1 m told at gain 1, straight ahead
    learner.good_fix(Pose2(1.9, 0.0, 0.0))  # the fixes show 0.9 m
    assert learner.gains[0] == pytest.approx(0.9, rel=1e-6)


def test_gain_learner_ignores_a_window_no_gain_explains(settings):
    """Pushing against a wall: the commands said 1 m, the fixes show none."""
    learner = GainLearner(settings.behaviours.localise)
    learner.good_fix(Pose2(1.0, 0.0, 0.0))
    for _ in range(10):
        learner.step(0.1, 0.0, 0.0, 0.0, 0.2)
    learner.good_fix(Pose2(1.0, 0.0, 0.0))
    assert learner.gains == (1.0, 1.0, 1.0)


def test_pose2_compose_and_inverse_agree_with_the_frame_helpers():
    pose, step = Pose2(1.0, 2.0, 0.7), Pose2(0.3, -0.1, -0.2)
    moved = pose.compose(step)
    assert moved.xy == pytest.approx(from_frame(step.xy, pose.xy, pose.yaw))
    assert moved.yaw == pytest.approx(0.5)
    back = moved.compose(step.inverse())
    assert np.allclose(back, pose)
    assert pose.relative(pose.apply((0.4, 0.2))) == pytest.approx((0.4, 0.2))


# -- what Confirm balls confirms ------------------------------------------------------------

def _frame(k, blue=()):
    from corral.perception.observation import Observation
    from tests.behaviour_harness import balls
    return Observation(k / 30, balls(blue), frame=k)


@pytest.mark.parametrize(("sightings", "confirmed"), [
    ([True], False),                  # one frame: a blob, not yet a ball
    ([True, True], True),             # two running
    ([True, False, True], True),      # seen, missed, seen: as the docstring says
    ([True, False, False, True], False),  # two misses in a row: the track was dropped
])
def test_confirm_counts_matched_frames_with_one_miss_allowed(settings, sightings, confirmed):
    from corral.perception.confirm import Confirmer
    confirm = Confirmer(settings.confirm)
    out = None
    for k, seen in enumerate(sightings):
        out = confirm.update(_frame(k, [(1.5, 0.2)] if seen else []), (0.0, 0.0, 0.0))
    assert bool(out.blue) == confirmed
