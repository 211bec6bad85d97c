"""SearchBlue, SearchGoal and SearchFromVantage alone (behaviours/search.py)."""

from __future__ import annotations

import math

import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.search import SearchBlue, SearchFromVantage, SearchGoal
from corral.perception.geometry import distance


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


def _turn_ticks(b, board):
    """Ticks of one whole SearchGoal turn (to give_up_deg at its two speeds), and some."""
    fast = math.radians(b.search.slow_after_deg) / b.drive.turn_rate(b.search.turn_speed)
    slow = math.radians(b.search.give_up_deg - b.search.slow_after_deg) / \
        b.drive.turn_rate(b.search.slow_speed)
    return int((fast + slow) / board.dt) + 5


def _search_goal(b):
    return SearchGoal(b.search, b.drive, b.route, b.arena, b.fetch.match_m,
                      basket=(b.arena.green_x_m, 0.0))


def test_search_goal_slows_down_after_270_degrees(b, board):
    board.plan()
    search = _search_goal(b)
    speeds = []
    for _ in range(_turn_ticks(b, board)):
        status, cmd = board.tick(search)
        assert status == Status.RUNNING  # never FAILURE: the mission must go on
        speeds.append(abs(cmd.turn))
    slow_from = speeds.index(b.search.slow_speed)
    turned = slow_from * b.drive.turn_rate(b.search.turn_speed) * board.dt
    assert math.degrees(turned) == pytest.approx(b.search.slow_after_deg, abs=2.0)


def test_search_goal_that_finds_nothing_moves_to_look_from_in_front_of_the_basket(b, board):
    """A full turn with no green ball: it drives toward the first vantage point (by the pose),
    facing the basket, and once there turns again."""
    board.plan()
    basket = (b.arena.green_x_m, 0.0)
    search = _search_goal(b)
    board.set(K.POSE, (0.6, 0.9, 0.0))  # near the basket, facing away from it
    for _ in range(_turn_ticks(b, board)):
        status, cmd = board.tick(search)
    vantage = (basket[0] + b.search.vantage_m[0], 0.0)
    status, cmd = board.tick(search)
    assert status == Status.RUNNING and search.vantage == vantage
    assert cmd.forward > 0 and cmd.left < 0  # ahead (+x) and to the right (-y), body frame
    board.set(K.POSE, (vantage[0], vantage[1] + 0.05, math.pi))  # there, facing the basket
    status, cmd = board.tick(search)
    assert status == Status.RUNNING and search.vantage is None and cmd.turn != 0.0
    assert cmd.forward == cmd.left == 0.0


def _after_a_full_turn(b, board, search, pose):
    board.plan()
    board.set(K.POSE, pose)
    for _ in range(_turn_ticks(b, board)):
        board.tick(search)
    return board.tick(search)


def test_search_goal_turns_to_face_the_basket_by_the_route_s_gain_in_units(b, board):
    """The basket 10° to the left as it moves: the turn command is the route's gain per
    radian of that bearing (1/rad), not the bearing taken as a fraction of full scale."""
    search = _search_goal(b)
    status, cmd = _after_a_full_turn(b, board, search, (0.6, 0.9, 0.0))
    board.set(K.POSE, (1.2, 0.0, math.pi - math.radians(10)))  # on the way, basket 10° left
    pose = board.get(K.POSE)
    rel = pose.relative(search.basket)
    status, cmd = board.tick(search)
    expected = min(b.route.max_turn, b.route.turn_gain * math.atan2(rel[1], rel[0]))
    assert cmd.turn == pytest.approx(expected) and expected != pytest.approx(
        math.atan2(rel[1], rel[0]))


def test_search_goal_s_vantage_move_goes_round_a_red_ball_on_the_way(b, board):
    """A red ball (surveyed) on the straight line to the first vantage point: the route's
    first waypoint leaves the line by the clearance, and the command is not straight at
    the point."""
    red = (1.0, 0.0)
    board.set(K.LANDMARKS, (("red", *red),))
    search = _search_goal(b)
    status, cmd = _after_a_full_turn(b, board, search, (0.5, 0.0, 0.0))
    vantage = (b.arena.green_x_m + b.search.vantage_m[0], 0.0)
    assert search.vantage == vantage and search.points
    from corral.perception.geometry import segment_distance
    corner = search.points[0]
    assert segment_distance(red, (0.5, 0.0), corner) >= b.route.red_clear_m - 1e-6
    assert abs(cmd.left) > 0.05  # it steps aside, not straight on into the ball


def test_search_goal_skips_a_vantage_point_beside_a_red_ball(b, board):
    """A red ball at the first vantage point: it goes to look from the second."""
    first = (b.arena.green_x_m + b.search.vantage_m[0], 0.0)
    board.set(K.LANDMARKS, (("red", first[0], first[1] + 0.1),))
    search = _search_goal(b)
    _after_a_full_turn(b, board, search, (0.6, 0.9, 0.0))
    assert search.vantage == (b.arena.green_x_m + b.search.vantage_m[1], 0.0)


def _search(b) -> SearchFromVantage:
    return SearchFromVantage(b.fetch, b.route, b.drive, b.arena)


def test_the_search_looks_from_each_vantage_point_nearest_first(b):
    from tests.behaviour_harness import Board
    board = Board(drive=b.drive)
    board.set(K.POSE, (4.5, -0.2, 0.0))
    search = _search(b)
    visits, turned_at = [], []
    for _ in range(int(b.fetch.give_up_s / board.dt)):
        status, cmd = board.tick(search)
        if status != Status.RUNNING:
            break
        if "looking" in search.feedback_message:
            point = search.left[0]
            if not visits or visits[-1] != point:
                visits.append(point)
                turned_at.append(board.get(K.POSE)[:2])
            assert cmd.turn > 0 and cmd.forward == cmd.left == 0.0  # turning on the spot
    assert visits[0] == (4.2, 0.0)  # the nearest
    assert len(visits) >= 3 and len(set(visits)) == len(visits)  # in give_up_s
    assert all(distance(p, q) <= 2 * b.route.waypoint_m + b.route.grid_m
               for p, q in zip(visits, turned_at, strict=True))


def test_the_search_gives_up_after_its_time(b, board):
    search = _search(b)
    status = Status.RUNNING
    for _ in range(int((b.fetch.give_up_s + 1) / board.dt)):
        status = board.tick(search)[0]
        if status != Status.RUNNING:
            break
    assert status == Status.FAILURE and "given up" in search.feedback_message
    assert board.now <= b.fetch.give_up_s + 2 * board.dt


def test_the_search_goes_round_a_red_ball_it_meets_on_the_way(b):
    """A red ball seen on the straight way between two vantage points: planned round,
    never met, and the search goes on to the next point."""
    import dataclasses

    from tests.behaviour_harness import Board
    board = Board(drive=b.drive)
    board.set(K.POSE, (3.0, 0.8, 0.0))  # at the first point: next, (4.2, 0.0)
    search = SearchFromVantage(dataclasses.replace(b.fetch, give_up_s=60.0), b.route,
                               b.drive, b.arena)
    red = (3.6, 0.4)  # half way between them
    trail = []
    look_s = b.fetch.look_deg / (b.fetch.turn_speed * b.drive.turn_full_deg_s)
    for _ in range(int(20 / board.dt)):  # it looks first, then sets off; the red one is
        late = board.now > look_s + 0.5  # seen only once it is on its way
        board.set(K.LANDMARKS, (("red", *red),) if late else ())
        assert board.tick(search)[0] == Status.RUNNING
        trail.append(board.get(K.POSE)[:2])
    assert min(distance(p, red) for p in trail) >= b.route.pass_m
    assert min(distance(p, (4.2, 0.0)) for p in trail) <= 2 * b.route.waypoint_m
