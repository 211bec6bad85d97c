"""Knowing which balls it holds: a pick-up seen and one missed, the balls missing kept where
they are seen, going back for one, and the vantage-point search."""

from __future__ import annotations

import math

import py_trees
import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.algorithms.balls import RESTING, BallEstimate
from corral.behaviours.algorithms.pickups import Held
from corral.behaviours.held import CheckPickup, WatchPickups
from corral.behaviours.track_blue import TrackBlue
from corral.perception.geometry import distance
from corral.trees.mission import fetch_the_rest
from tests.behaviour_harness import look_until_done


def _held(*places) -> tuple[Held, ...]:
    return tuple(Held(p, True, 0.0) for p in places)


def _watch(b) -> WatchPickups:
    return WatchPickups(b.fetch, b.memory, b.arena.start)


def _frames(board, watch, blue=(), n=1):
    """``n`` new frames showing ``blue`` (robot frame), each ticked once."""
    for _ in range(n):
        board.frame = getattr(board, "frame", 0) + 1
        board.see(blue=blue, frame=board.frame)
        board.tick(watch)


def test_a_push_that_ends_counts_its_ball_held_where_the_mouth_took_it(b, board):
    track = TrackBlue(0, b.track, b.drive, b.arena, start=b.arena.start)
    board.plan()
    board.see(blue=[(b.track.near_m - 0.05, 0.0)])
    for _ in range(int(10 / board.dt)):
        board.see(blue=[(b.track.near_m - 0.05, 0.0)] if board.now < 0.2 else [])
        if board.tick(track)[0] != Status.RUNNING:
            break
    held = board.get(K.HELD)
    assert len(held) == 1 and held[0].sure  # seen centred up to the edge of the view
    assert distance(held[0].place, (0.45 + b.arena.mouth_x_m, 0.0)) < 1e-9


def test_a_pick_up_seen_stays_held(b, board):
    board.set(K.HELD, (Held((0.61, 0.0), True, 0.0),))
    watch = _watch(b)
    _frames(board, watch, blue=[], n=int(b.fetch.recheck_s / board.dt))
    assert board.get(K.HELD) == (Held((0.61, 0.0), True, 0.0),) and board.get(K.MISSING) == ()


def test_a_ball_seen_on_the_floor_after_an_unsure_push_was_not_taken_in(b, board):
    board.set(K.HELD, (Held((0.61, 0.0), False, 0.0),))
    watch = _watch(b)
    _frames(board, watch, n=3)
    _frames(board, watch, blue=[(0.6, 0.1)])  # rolled on: at 1.05 m, 0.45 m from 0.61
    assert board.get(K.HELD) == ()
    assert distance(board.get(K.MISSING)[0], (1.05, 0.1)) < 1e-9


def test_a_pick_up_seen_is_not_undone_by_a_ball_near_it(b, board):
    board.set(K.HELD, (Held((0.61, 0.0), True, 0.0),))
    watch = _watch(b)
    _frames(board, watch, blue=[(0.6, 0.1)])
    assert board.get(K.HELD) == (Held((0.61, 0.0), True, 0.0),) and board.get(K.MISSING) == ()


def test_a_ball_seen_long_after_its_pick_up_does_not_undo_it(b, board):
    board.set(K.HELD, (Held((0.61, 0.0), False, 0.0),))
    watch = _watch(b)
    _frames(board, watch, n=int((b.fetch.recheck_s + 1) / board.dt))
    _frames(board, watch, blue=[(0.6, 0.1)])
    assert board.get(K.HELD) == (Held((0.61, 0.0), False, 0.0),)


def test_another_planned_ball_near_the_pick_up_is_not_the_missed_one(b, board):
    board.plan(targets=((0.6, 0.1), (3, 1), (3, -1)))  # survey frame: the start is (0.45, 0)
    board.set(K.TAKEN, (1,))
    board.set(K.HELD, (Held((0.61, 0.0), False, 0.0),))
    watch = _watch(b)
    _frames(board, watch, blue=[(0.6, 0.1)])
    assert board.get(K.HELD) == (Held((0.61, 0.0), False, 0.0),)


def test_a_missing_ball_is_kept_where_it_is_seen_and_dropped_when_not_there(b, board):
    board.set(K.MISSING, ((1.05, 0.1),))
    watch = _watch(b)
    _frames(board, watch, blue=[(0.8, 0.2)])  # it rolled: now at 1.25, 0.2
    assert distance(board.get(K.MISSING)[0], (1.25, 0.2)) < 1e-9
    _frames(board, watch, blue=[], n=b.fetch.unseen_frames - 1)  # in view, not seen ...
    assert len(board.get(K.MISSING)) == 1
    _frames(board, watch, blue=[])
    assert board.get(K.MISSING) == ()  # ... for unseen_frames: not there


def test_a_missing_ball_out_of_view_is_kept(b, board):
    board.set(K.MISSING, ((0.45, 1.0),))  # beside the robot: the camera does not look there
    watch = _watch(b)
    _frames(board, watch, n=3 * b.fetch.unseen_frames)
    assert board.get(K.MISSING) == ((0.45, 1.0),)


def _on_floor(x: float, y: float, frames: int = 10) -> BallEstimate:
    """A blue ball the model has on the floor, seen in ``frames`` frames."""
    return BallEstimate(7, "blue", x, y, 0.0, 0.0, ((1e-4, 0.0), (0.0, 1e-4)), RESTING, 0.0,
                        frames, None, None, None, 0.0, 0.3, None)


def test_no_more_pick_ups_are_believed_than_the_balls_on_the_floor_leave(b, board):
    """Every stage over, three pick-ups believed, yet the model has a blue ball on the floor
    (seen in many frames): one of the three was not, the least sure and latest; the ball
    on the floor is to be fetched. Once homeward, the belief stands."""
    board.plan(collected_by=(1, 2, 3))
    board.set(K.COLLECTED, 3)
    held = (Held((2.0, 0.0), True, 1.0), Held((3.0, 1.0), False, 2.0),
            Held((3.0, -1.0), True, 3.0))
    board.set(K.HELD, held)
    board.set(K.BALLS, (_on_floor(4.2, 0.5),))
    watch = _watch(b)
    _frames(board, watch)
    assert board.get(K.HELD) == (held[0], held[2])  # the unsure one was not taken in
    assert (4.2, 0.5) in board.get(K.MISSING)
    board.set(K.HELD, held)
    board.set(K.HOMEWARD, True)
    _frames(board, watch)
    assert board.get(K.HELD) == held


def test_with_a_ball_missing_it_goes_back_for_it(settings):
    """Two held, one seen on the floor behind: the fetch drives toward where it was seen,
    facing it, instead of going home."""
    from tests.behaviour_harness import Board
    b = settings.behaviours
    board = Board(drive=b.drive)
    board.set(K.POSE, (4.0, 0.0, 0.0))
    board.set(K.HELD, _held((2.0, 0.5), (3.0, -0.5)))
    board.set(K.MISSING, ((2.0, -1.0),))
    tree = fetch_the_rest(settings)
    for _ in range(int(10 / board.dt)):
        assert board.tick(tree)[0] == Status.RUNNING
        if tree.tip().name != "FollowRoute fetch":
            break
    pose = board.get(K.POSE)
    assert distance(pose[:2], (2.0, -1.0)) <= b.route.fetch_approach_m + 2 * b.route.waypoint_m
    facing = math.atan2(-1.0 - pose[1], 2.0 - pose[0])
    assert abs(math.remainder(facing - pose[2], 2 * math.pi)) < 0.5  # it looks at the place


def test_all_held_it_goes_home(settings, board):
    board.set(K.HELD, _held((2.0, 0.5), (3.0, -0.5), (1.0, 0.0)))
    assert board.tick(fetch_the_rest(settings))[0] == Status.SUCCESS


def test_given_up_it_goes_home_without_the_rest(settings):
    from tests.behaviour_harness import Board
    board = Board(drive=settings.behaviours.drive)
    board.set(K.HELD, _held((2.0, 0.5)))
    tree = fetch_the_rest(settings)
    status = Status.RUNNING
    for _ in range(int((settings.behaviours.fetch.give_up_s + 2) / board.dt)):
        status = board.tick(tree)[0]
        if status != Status.RUNNING:
            break
    assert status == Status.SUCCESS
    assert isinstance(tree.children[-1], py_trees.behaviours.Success)
    assert tree.children[-1].status == Status.SUCCESS


def test_a_push_lost_from_view_aside_is_not_sure(b, board):
    track = TrackBlue(0, b.track, b.drive, b.arena, start=b.arena.start)
    board.plan()
    aside = (b.track.near_m - 0.05, b.track.line_up_band_m - 0.005)  # pushed, but off-centre
    for _ in range(int(10 / board.dt)):
        board.see(blue=[] if board.get(K.PUSHING) else [aside])  # lost once the push began
        if board.tick(track)[0] != Status.RUNNING:
            break
    assert len(board.get(K.HELD)) == 1 and not board.get(K.HELD)[0].sure


def _check(b, board, place):
    board.set(K.HELD, (Held(place, False, 0.0),))
    return CheckPickup(b.fetch, b.memory, "Check pick-up 1")


def test_an_unsure_pick_up_backs_off_to_look_and_is_then_sure(b):
    from tests.behaviour_harness import Board
    board = Board(drive=b.drive)
    check = _check(b, board, (0.61, 0.0))  # the mouth's place: under the camera's view
    status, backed = look_until_done(board, check, 2 * b.fetch.check_s)
    assert backed and status == Status.SUCCESS and board.get(K.HELD)[0].sure
    assert board.get(K.POSE)[0] < 0.45 - 0.05  # it backed off to see the place
    assert board.now < b.fetch.check_s  # it saw the place: no need to wait out the time


def test_an_unsure_pick_up_seen_on_the_floor_is_missing(b):
    from tests.behaviour_harness import Board
    board = Board(drive=b.drive)
    check, watch = _check(b, board, (0.61, 0.0)), _watch(b)
    for frame in range(int(b.fetch.check_s / board.dt)):
        ball = board.get(K.POSE)
        board.see(blue=[(0.61 - ball[0], 0.0)], frame=frame)  # the ball never went in
        board.tick(watch)
        if board.tick(check)[0] != Status.RUNNING:
            break
    assert board.get(K.HELD) == () and len(board.get(K.MISSING)) == 1


@pytest.mark.parametrize("doubt", [0.02, 0.30])
def test_a_push_the_filter_doubts_is_unsure_and_looked_at(b, doubt):
    """The ball was seen centred to the edge of the view, but the turn before the push was
    still dying out as the push went blind: with the turn gain doubted by 30 %, where that
    motion put the ball is not sure to be in the mouth, so the pick-up is unsure and Check
    pick-up backs off to look; with the gain known to 2 %, the pick-up is sure."""
    from corral.behaviours.blackboard import GAINS_SIGMA
    from corral.transport.codec import MotionCommand
    from tests.behaviour_harness import Board
    board = Board(drive=b.drive)
    board.plan()
    board.set(GAINS_SIGMA, (0.02, 0.02, doubt))
    track = TrackBlue(0, b.track, b.drive, b.arena, start=b.arena.start, margins=b.margins)
    board.set(K.SENT, MotionCommand(turn=0.6))  # the rough turn's last tick
    board.see(blue=[(b.track.near_m - 0.05, 0.0)])
    for _ in range(int(10 / board.dt)):
        if board.tick(track)[0] != Status.RUNNING:
            break
        board.see()  # under the camera from the first push tick
    held = board.get(K.HELD)
    assert len(held) == 1 and held[0].sure == (doubt < 0.1)
    if held[0].sure:
        return
    check = CheckPickup(b.fetch, b.memory, "Check pick-up 1")
    status, cmd = board.tick(check)
    assert status == Status.RUNNING and cmd.forward < 0  # backs off to look at the place
