"""The progress conditions alone (behaviours/progress.py): which planned stages are left,
a blue ball in view, every ball held, and Homeward."""

from __future__ import annotations

from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.algorithms.pickups import Held
from corral.behaviours.progress import AllHeld, BallDone, BlueInView, Homeward
from corral.transport.codec import STOP


def _held(*places) -> tuple[Held, ...]:
    return tuple(Held(p, True, 0.0) for p in places)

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


def test_every_ball_held_counts_the_held(board):
    held = AllHeld(3)
    board.set(K.HELD, _held((1.0, 0.0), (2.0, 0.0)))
    assert board.tick(held)[0] == Status.FAILURE
    board.set(K.HELD, _held((1.0, 0.0), (2.0, 0.0), (3.0, 0.0)))
    assert board.tick(held)[0] == Status.SUCCESS


def test_once_homeward_a_halt_does_not_send_it_fetching_again(board):
    """Homeward records that the fetch is over: a halt that restarts the run asks Every
    ball held? again, and it holds, with a ball short, so the robot goes on home."""
    held = AllHeld(3)
    board.set(K.HELD, _held((1.0, 0.0), (2.0, 0.0)))
    assert board.tick(held)[0] == Status.FAILURE
    assert board.tick(Homeward()) == (Status.SUCCESS, STOP)
    assert board.get(K.HOMEWARD) is True
    assert board.tick(held)[0] == Status.SUCCESS


def test_blue_in_view_is_a_condition_on_this_tick_s_observation(board):
    in_view = BlueInView()
    board.see(red=[(1.0, 0.0)])
    assert board.tick(in_view) == (Status.FAILURE, STOP)
    board.see(blue=[(1.0, 0.2)])
    assert board.tick(in_view) == (Status.SUCCESS, STOP)  # it never commands
    board.see(red=[(1.0, 0.0)])
    board.set(K.PUSHING, True)  # a push goes on with its ball too near to be seen
    assert board.tick(in_view) == (Status.SUCCESS, STOP)
