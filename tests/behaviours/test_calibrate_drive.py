"""The drive calibration's behaviours alone (behaviours/calibrate_drive.py): the timed moves, the
green balls, the return to the start."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.algorithms.calibrate_drive import Move
from corral.behaviours.calibrate_drive import (
    MeasurePose,
    MoveDone,
    MovesBegun,
    ReturnToStart,
    SeeGreens,
    TimedMove,
    WiredAsConfigured,
    basket_pose,
)
from corral.perception.geometry import Pose2, to_frame
from corral.perception.observation import Observation
from tests.behaviour_harness import balls
from tests.synthetic import DRIVE_SPEEDS, drive_moves


def test_timed_move_holds_then_stops_then_records(settings, board):
    move = TimedMove("left at 0.30", "left", 0.3, hold_s=0.5, settle_s=0.3)
    commands = []
    status = Status.RUNNING
    while status == Status.RUNNING:
        status, cmd = board.tick(move)
        commands.append(cmd.left)
    held = [c for c in commands if c == 0.3]
    assert 0.5 <= len(held) * board.dt <= 0.5 + board.dt + 1e-9 and commands[-1] == 0.0
    (recorded,) = board.get(K.DRIVE_MOVES)
    assert recorded.axis == "left"
    assert recorded.hold_s == pytest.approx(len(held) * board.dt)  # as held, tick by tick
    assert board.tick(MoveDone("left at 0.30"))[0] == Status.SUCCESS
    assert board.tick(MoveDone("right at 0.30"))[0] == Status.FAILURE


def test_once_the_moves_have_begun_the_green_balls_are_not_asked_for_again(board):
    """After the safety guard held the robot mid-probe (a turn may leave one green ball out
    of view), the moves go on: only the very start needs both green balls at once."""
    assert board.tick(MovesBegun())[0] == Status.FAILURE
    board.set(K.DRIVE_MOVES, [Move("probe turn left at 0.30", "turn", 0.3, 1.0, 1.5, 3.0,
                                   kind="probe")])
    assert board.tick(MovesBegun())[0] == Status.SUCCESS


def test_see_greens_waits_then_fails_without_them(settings, board):
    see = SeeGreens(settings.behaviours.arena, wait_s=0.2)
    board.set(K.RAW_OBSERVATION, None)
    status = board.tick(see)[0]
    while status == Status.RUNNING:
        status = board.tick(see)[0]
    assert status == Status.FAILURE and board.now >= 0.2


def _greens_from(pose: Pose2, arena, both: bool = True):
    """The green balls as the camera at ``pose`` sees them (robot frame)."""
    sides = (1, -1) if both else (1,)
    return [to_frame((arena.green_x_m, side * arena.green_half_spacing_m), pose.xy, pose.yaw)
            for side in sides]


def test_basket_pose_takes_the_pair_at_the_basket_s_spacing(settings):
    arena = settings.behaviours.arena
    pose = Pose2(1.6, 0.1, math.pi - 0.05)
    over_the_wall = (2.4, 0.1)  # a green thing beyond the basket wall
    seen = balls([*_greens_from(pose, arena), over_the_wall])
    found = basket_pose(Observation(0.0, (), (), seen), arena)
    assert found == pytest.approx(pose, abs=1e-9)


def test_return_to_start_refuses_to_chase_a_pose_far_from_the_start(settings, board):
    back = ReturnToStart("Back", settings.behaviours.drive)
    start = [(k / 30, Pose2(1.6, 0.0, math.pi)) for k in range(15)]
    board.set(K.DRIVE_POSES, start + [(board.now, Pose2(1.6, 0.1, math.pi))] * 8)
    status, cmd = board.tick(back)
    # 10 cm toward world +y, facing world -x: the start lies to the robot's left
    assert status == Status.RUNNING and cmd.left > 0 and cmd.forward == cmd.turn == 0.0
    board.set(K.DRIVE_POSES, start + [(board.now + k / 30, Pose2(0.5, 1.0, math.pi))
                                      for k in range(9)])
    assert board.tick(back)[0] == Status.FAILURE  # 1.5 m off: a wrong pose, not a drift


def test_measure_pose_records_each_new_frame_s_pose_once(settings, board):
    arena = settings.behaviours.arena
    measure = MeasurePose(arena)
    here, there = Pose2(1.6, 0.0, math.pi), Pose2(1.5, 0.05, math.pi - 0.1)

    def frame(k: int, pose: Pose2, both: bool = True) -> None:
        board.set(K.RAW_OBSERVATION, Observation(0.1 * k, (), (), balls(_greens_from(
            pose, arena, both)), frame=k))

    frame(1, here)
    assert board.tick(measure)[0] == Status.SUCCESS
    assert board.tick(measure)[0] == Status.SUCCESS  # the same frame again: not twice
    frame(2, there, both=False)  # one green ball: no pose in it
    board.tick(measure)
    frame(3, there)
    board.tick(measure)
    poses = board.get(K.DRIVE_POSES)
    assert [t for t, _ in poses] == pytest.approx([0.1, 0.3])  # stamped at each capture
    assert poses[0][1] == pytest.approx(here, abs=1e-9)
    assert poses[1][1] == pytest.approx(there, abs=1e-9)


@pytest.mark.parametrize(("mix", "says"), [
    (None, None),
    ([[1, 0, 0], [0, 1, 0], [0, 0, -1]], "turn moved along turn (-1)"),
    ([[0, 1, 0], [1, 0, 0], [0, 0, 1]], "forward moved along left (+1)"),
])
def test_wired_as_configured_fails_naming_an_axis_that_moved_wrong(settings, board, mix, says):
    moves, samples = drive_moves(DRIVE_SPEEDS, tau=0.2, dead=0.04, noise=0.3,
                                 rng=np.random.default_rng(5), mix=mix)
    probes = [dataclasses.replace(m, kind="probe") for m in moves if abs(m.command) == 0.3]
    board.set(K.DRIVE_MOVES, probes + [m for m in moves if abs(m.command) != 0.3])
    board.set(K.DRIVE_POSES, samples)
    drive = dataclasses.replace(settings.behaviours.drive, forward_full_mps=DRIVE_SPEEDS[0],
                                lateral_full_mps=DRIVE_SPEEDS[1],
                                turn_full_deg_s=math.degrees(DRIVE_SPEEDS[2]))
    wired = WiredAsConfigured(drive, rest_s=0.8)
    status = board.tick(wired)[0]
    if says is None:
        assert status == Status.SUCCESS
    else:
        assert status == Status.FAILURE and says in wired.feedback_message
