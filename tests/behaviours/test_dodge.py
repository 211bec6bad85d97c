"""The dodge's strategies alone (behaviours/dodge.py): SideOpen, LaneDodge, Detour, BackOut."""

from __future__ import annotations

import math

from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.algorithms.lanes import RIGHT
from corral.behaviours.dodge import BackOut, Detour, DetourAllowed, DodgeMemory, LaneDodge, SideOpen
from corral.transport.codec import MotionCommand
from tests.behaviour_harness import Board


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
