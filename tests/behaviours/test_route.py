"""FollowRoute and ProgressGuard (behaviours/route.py): commitment, replanning, and a livelock
broken."""

from __future__ import annotations

import math

import py_trees
import pytest
from py_trees.common import Status
from py_trees.composites import Selector

from corral.behaviours import blackboard as K
from corral.behaviours.algorithms.routes import Route, short_of, straight_clear
from corral.behaviours.base import MissionBehaviour
from corral.behaviours.route import HOME, FollowRoute, ProgressGuard
from corral.perception.geometry import distance

SCREEN = ((3.0, -0.6), (3.0, 0.0), (3.0, 0.6))  # the red screen of tests/scenarios/hard


def surveyed(reds) -> tuple[tuple[str, float, float], ...]:
    """Red balls as the survey's landmarks (world frame): what every leg routes around."""
    return tuple(("red", x, y) for x, y in reds)


def _home_leg(b, board, pose, reds=SCREEN) -> FollowRoute:
    board.set(K.POSE, pose)
    board.set(K.LANDMARKS, surveyed(reds))
    return FollowRoute(HOME, b.route, b.drive, b.arena, b.align, b.fetch)


def test_a_clear_straight_way_is_left_to_the_reflexes(b, board):
    follow = _home_leg(b, board, (3.8, 0.0, math.pi), reds=[(3.0, 1.2)])
    assert board.tick(follow)[0] == Status.FAILURE
    assert follow.feedback_message == "straight way clear"


def test_the_route_is_driven_round_the_screen_and_kept(b):
    from tests.behaviour_harness import Board
    board = Board(drive=b.drive)
    follow = _home_leg(b, board, (3.8, 0.0, math.pi))
    trail, status = [], Status.RUNNING
    for _ in range(int(40 / board.dt)):
        status = board.tick(follow)[0]
        trail.append(board.get(K.POSE)[:2])
        if status != Status.RUNNING:
            break
    assert status == Status.FAILURE and follow.feedback_message in ("there", "route's end",
                                                                    "straight way clear")
    assert board.get(K.ROUTE).replans <= 2  # committed: planned again only where the body,
    # cutting a corner, came within blocked_m of a red ball: not every tick
    assert min(distance(p, r) for p in trail for r in SCREEN) >= b.route.pass_m  # corners cut
    basket = (b.arena.green_x_m, 0.0)  # where it hands over, the way on is clear
    assert straight_clear(trail[-1], short_of(trail[-1], basket, b.align.handoff_m), SCREEN,
                          b.route.pass_m)
    assert max(abs(y) for _, y in trail) >= 0.6 + b.route.blocked_m  # round an end


def test_a_new_red_ball_on_the_route_makes_it_plan_again(b, board):
    follow = _home_leg(b, board, (3.8, 0.0, math.pi))
    assert board.tick(follow)[0] == Status.RUNNING
    route = board.get(K.ROUTE)
    assert route.replans == 1
    board.tick(follow)
    assert board.get(K.ROUTE).replans == 1  # nothing changed: kept
    a, c = route.points[0], route.points[1]
    middle = ((a[0] + c[0]) / 2, (a[1] + c[1]) / 2)
    board.set(K.LANDMARKS, surveyed([*SCREEN, middle]))
    assert board.tick(follow)[0] == Status.RUNNING
    assert board.get(K.ROUTE).replans == 2 and follow.feedback_message.startswith("blocked")


def test_a_pose_jump_makes_it_plan_again(b, board):
    follow = _home_leg(b, board, (3.8, 0.0, math.pi))
    board.tick(follow)
    x, y, yaw = board.get(K.POSE)
    board.set(K.POSE, (x, y - 3 * b.route.jump_m, yaw))
    board.tick(follow)
    assert board.get(K.ROUTE).replans == 2 and follow.feedback_message.startswith("pose jumped")


def test_it_faces_the_target_while_it_moves_aside(b, board):
    follow = _home_leg(b, board, (3.8, 0.0, math.pi / 2))  # facing the side wall
    status, cmd = board.tick(follow)
    assert status == Status.RUNNING and cmd.turn > 0  # turning toward the basket (behind-left)


class Dither(MissionBehaviour):
    """A reflex that livelocks: one step left, one step right, for ever (the red screen's)."""

    def __init__(self) -> None:
        super().__init__("Dither")

    def update(self) -> Status:
        self.drive(left=0.5 if int(self.now / 1.5) % 2 else -0.5)
        return Status.RUNNING


def test_no_progress_for_the_window_forces_a_new_route(b, board):
    board.set(K.POSE, (3.8, 0.0, math.pi))
    guard = ProgressGuard(HOME, b.route, b.arena, b.align, b.fetch)
    fired = []
    for _ in range(int(3 * b.route.guard_window_s / board.dt)):
        status = board.tick(guard)[0]
        fired.append(status == Status.RUNNING)
    assert sum(fired) == 2 and fired.index(True) * board.dt == pytest.approx(
        b.route.guard_window_s, abs=2 * board.dt)
    route = board.get(K.ROUTE)
    assert route.forced and route.stalls == 2 and len(route.keep_out) == 2
    assert "no progress" in guard.feedback_message


def test_progress_keeps_the_guard_quiet(b):
    from tests.behaviour_harness import Board
    board = Board()
    board.set(K.POSE, (3.8, 0.0, math.pi))
    guard = ProgressGuard(HOME, b.route, b.arena, b.align, b.fetch)
    for _ in range(int(3 * b.route.guard_window_s / board.dt)):
        x, y, yaw = board.get(K.POSE)
        board.set(K.POSE, (x - 0.1 * board.dt, y, yaw))  # 0.1 m/s toward the basket
        assert board.tick(guard)[0] == Status.FAILURE
    assert board.get(K.ROUTE) == Route("")


def test_the_guard_breaks_a_livelock(b):
    """Reflexes dither before a screen the map does not hold (no red ball known); the
    guard sees no progress, forces a route round where it stalled, and the leg goes on."""
    from tests.behaviour_harness import Board
    board = Board(drive=b.drive)
    board.set(K.POSE, (3.8, 0.0, math.pi))
    leg = Selector("Approach the basket", memory=False, children=[
        ProgressGuard(HOME, b.route, b.arena, b.align, b.fetch),
        FollowRoute(HOME, b.route, b.drive, b.arena, b.align, b.fetch), Dither()])
    tree = py_trees.trees.BehaviourTree(leg)
    start = distance(board.get(K.POSE)[:2], (b.arena.green_x_m, 0.0))
    for _ in range(int(3 * b.route.guard_window_s / board.dt)):
        board.tick(tree.root)
        if board.get(K.ROUTE).forced:
            break
    dithered = distance(board.get(K.POSE)[:2], (b.arena.green_x_m, 0.0))
    assert board.now == pytest.approx(b.route.guard_window_s, abs=3 * board.dt)
    assert dithered > start - b.route.guard_progress_m  # the reflex alone got nowhere ...
    for _ in range(int(15 / board.dt)):
        board.tick(tree.root)
    basket = (b.arena.green_x_m, 0.0)
    assert distance(board.get(K.POSE)[:2], basket) < start - 1.5  # ... the route did


def test_a_leg_handed_to_the_reflexes_stays_theirs_until_the_guard_forces_it(b, board):
    follow = _home_leg(b, board, (3.8, 0.0, math.pi), reds=[(3.0, 1.2)])
    assert board.tick(follow)[0] == Status.FAILURE and board.get(K.ROUTE).handed
    board.set(K.LANDMARKS, surveyed(SCREEN))  # the reflexes' moves, or a ball seen late
    assert board.tick(follow)[0] == Status.FAILURE  # ... do not take the leg back
    assert follow.feedback_message == "the reflexes drive this leg"
    route = board.get(K.ROUTE)
    board.set(K.ROUTE, Route(route.leg, (), route.target, route.replans, True, (), 1, True))
    assert board.tick(follow)[0] == Status.RUNNING  # a stall: the guard forced a route
