"""The avoid-red subtree (behaviours/avoid_red.py): RedInPath, the dodge it runs, TurnBack."""

from __future__ import annotations

import math

import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.avoid_red import RedInPath, TurnBack, avoid_red
from corral.perception.geometry import to_frame
from corral.transport.codec import MotionCommand
from tests.behaviour_harness import Board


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


def test_turn_back_turns_to_the_target_and_records_the_turn(b, board):
    turn = TurnBack(b.avoid, b.drive, b.track.corridor_m, goal=False, name="Turn back 1",
                    sweep_clear_m=b.arena.sweep_clear_m)
    board.see(blue=[(1.0, 0.5)])  # to the left
    status, cmd = board.tick(turn)
    assert status == Status.RUNNING and cmd.turn == b.avoid.turn_speed
    board.see(blue=[(1.1, 0.0)])  # faced
    assert board.tick(turn)[0] == Status.SUCCESS
    turned = b.drive.turn_rate(b.avoid.turn_speed) * board.dt
    assert board.get(K.HEADING_CORRECTION) == pytest.approx(-turned)


def test_turn_back_does_not_turn_with_a_red_ball_by_the_corners(b, board):
    turn = TurnBack(b.avoid, b.drive, b.track.corridor_m, goal=False, name="Turn back 1",
                    sweep_clear_m=b.arena.sweep_clear_m)
    board.see(blue=[(1.0, 0.5)])
    board.set(K.RED_MEMORY, ((0.2, 0.2),))
    assert board.tick(turn) == (Status.SUCCESS, MotionCommand())
