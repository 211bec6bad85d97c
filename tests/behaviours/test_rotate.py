"""RotateRoughAngle alone (behaviours/rotate.py): closed on the heading, resumed, home."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.rotate import HOME, RotateRoughAngle
from corral.perception.geometry import wrap
from corral.transport.codec import MotionCommand
from tests.behaviour_harness import Board


def _instant(b):
    """The drive as the Board moves the body: at once (no latency, no response time)."""
    return dataclasses.replace(b.drive, response_time_s=0.0, latency_s=0.0, loop_delay_s=0.0)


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
    board = Board(drive=b.drive, gains=(1.0, 1.0, gain))
    board.plan(angles=(math.radians(45), 0.0, 0.0, 0.0))
    ticks = _turn(board, RotateRoughAngle(0, b.rotate, _instant(b), b.arena))
    assert all(c.turn > 0 for c in ticks if c.turn != 0)  # counter-clockwise
    assert board.get(K.POSE)[2] == pytest.approx(math.radians(45),
                                                 abs=math.radians(b.rotate.tolerance_deg))
    full = math.radians(45) / (b.drive.turn_rate(b.rotate.speed) * gain) / board.dt
    assert len(ticks) <= 1.5 * full + 10  # and without dawdling


def test_rotate_adds_and_clears_heading_correction(b):
    board = Board(drive=b.drive)
    board.plan(angles=(0.0, 0.0, 0.0, 0.0))
    board.set(K.HEADING_CORRECTION, -0.3)
    rot = RotateRoughAngle(0, b.rotate, _instant(b), b.arena)
    status, cmd = board.tick(rot)
    assert status == Status.RUNNING and cmd.turn == -b.rotate.speed
    assert board.get(K.HEADING_CORRECTION) == 0.0
    _turn(board, rot)
    assert board.get(K.POSE)[2] == pytest.approx(-0.3, abs=math.radians(b.rotate.tolerance_deg))


def test_a_halted_rotation_resumes_where_it_stopped(b):
    board = Board(drive=b.drive)
    board.plan(angles=(math.radians(90), 0.0, 0.0, 0.0))
    rot = RotateRoughAngle(0, b.rotate, _instant(b), b.arena)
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
    board = Board(drive=b.drive)
    board.plan(unseen=1)
    board.set(K.POSE, (2.0, 1.0, 0.0))
    _turn(board, RotateRoughAngle(HOME, b.rotate, _instant(b), b.arena, basket=(0.8, 0.0)))
    facing = math.atan2(0.0 - 1.0, 0.8 - 2.0)
    assert abs(wrap(board.get(K.POSE)[2] - facing)) <= math.radians(b.rotate.tolerance_deg)


def test_rotate_home_also_moves_toward_the_basket_once_it_is_not_behind(b):
    """The omnidirectional turn home: the body moves straight toward the basket while it
    turns, never backing toward it (the camera has not faced that way), and stops moving
    translate_standoff_m from it; turning on the spot when told to."""
    board = Board(drive=b.drive)
    board.plan(unseen=1)  # its ball at (2, 0) lies on the way: no move while it is there
    board.set(K.POSE, (3.0, 0.0, math.pi / 2))
    cmd = board.tick(RotateRoughAngle(HOME, b.rotate, _instant(b), b.arena, basket=(0.8, 0.0)))[1]
    assert cmd.turn > 0 and cmd.forward == cmd.left == 0.0
    board.set(K.TAKEN, (0, 1, 2))  # every planned ball is in
    board.set(K.TURN_DONE, ())
    board.set(K.POSE, (3.0, 0.0, 0.0))  # facing away from the basket at (0.8, 0)
    ticks = _turn(board, RotateRoughAngle(HOME, b.rotate, _instant(b), b.arena, basket=(0.8, 0.0)))
    assert ticks[0].forward == 0.0 and ticks[0].left == 0.0  # the basket is behind: turn only
    moving = [c for c in ticks if c.forward != 0.0 or c.left != 0.0]
    assert moving and all(c.forward >= 0.0 for c in moving)  # never backwards
    assert max(max(abs(c.forward), abs(c.left)) for c in moving) == \
        pytest.approx(b.rotate.translate_speed)
    assert board.get(K.POSE)[0] < 3.0 - 0.2  # it got nearer on the way round
    board.set(K.POSE, (0.8 + b.rotate.translate_standoff_m - 0.1, 0.0, math.pi / 2))
    board.set(K.TURN_DONE, ())
    near = _turn(board, RotateRoughAngle(HOME, b.rotate, _instant(b), b.arena, basket=(0.8, 0.0)))
    assert all(c.forward == 0.0 and c.left == 0.0 for c in near)  # within the standoff
    on_the_spot = dataclasses.replace(b.rotate, translate="none")
    board.set(K.POSE, (3.0, 0.0, math.pi / 2))
    board.set(K.TURN_DONE, ())
    spot = _turn(board, RotateRoughAngle(HOME, on_the_spot, b.drive, b.arena, basket=(0.8, 0.0)))
    assert all(c.forward == 0.0 and c.left == 0.0 for c in spot)


def test_rotate_home_does_not_move_toward_a_red_ball_on_the_way(b):
    board = Board(drive=b.drive)
    board.plan(unseen=1)
    board.set(K.TAKEN, (0, 1, 2))
    board.set(K.POSE, (3.0, 0.0, -math.pi / 2))  # the basket to the right, a red ball too
    board.set(K.RED_MEMORY, ((0.1, -1.0),))  # robot frame: 1 m to the right, on the line
    status, cmd = board.tick(RotateRoughAngle(HOME, b.rotate, _instant(b), b.arena,
                                              basket=(0.8, 0.0)))
    assert status == Status.RUNNING and cmd.turn < 0 and cmd.forward == cmd.left == 0.0
    board.set(K.RED_MEMORY, ((0.1, 0.6),))  # behind its other side: free to move
    board.set(K.TURN_DONE, ())
    cmd = board.tick(RotateRoughAngle(HOME, b.rotate, _instant(b), b.arena, basket=(0.8, 0.0)))[1]
    assert cmd.left < 0 and cmd.turn < 0


def test_rotate_to_a_later_ball_faces_where_the_survey_saw_it(b):
    """After the first ball the robot is rarely where the plan put it: the turn faces the
    surveyed ball from the pose, and a heading correction left by a dodge is not added."""
    board = Board(drive=b.drive)
    board.plan(targets=((2.0, 0.0), (3.0, 1.0), (3.0, -1.0)), angles=(0.0, 1.2, 0.0, 0.0))
    board.set(K.HEADING_CORRECTION, 0.4)
    board.set(K.POSE, (2.2, 0.3, 0.5))
    start = (0.45, 0.0, 0.0)
    _turn(board, RotateRoughAngle(1, b.rotate, _instant(b), b.arena, start=start))
    facing = math.atan2(1.0 - 0.3, 3.45 - 2.2)  # the ball at (3, 1) from the start, in world
    assert abs(wrap(board.get(K.POSE)[2] - facing)) <= math.radians(b.rotate.tolerance_deg)
    assert board.get(K.HEADING_CORRECTION) == 0.0


def test_a_turn_on_slow_wheels_stops_where_its_coast_ends_on_the_heading(b, settings):
    """0.35 s wheels and 0.1 s of command latency: told them, the turn ends its command
    early and coasts onto the planned 90° (within the tolerance once still); told 0.15 s
    wheels, it coasts well past."""
    from tests.sim_wheels import sim_wheels
    fresh = dataclasses.replace(b.drive, loop_delay_s=0.0)  # the Board's pose is current
    calibrated = dataclasses.replace(fresh, response_time_s=0.35, latency_s=0.10)
    final = {}
    for name, told in (("calibrated", calibrated), ("uncalibrated", fresh)):
        wheels = sim_wheels(settings, response_s=0.35, latency_s=0.10)  # the world's robot
        board = Board(drive=told, wheels=wheels)
        board.plan(angles=(math.radians(90), 0.0, 0.0, 0.0))
        _turn(board, RotateRoughAngle(0, b.rotate, told, b.arena))
        for _ in range(60):  # two seconds of STOP: the body coasts to rest
            board.move(MotionCommand())
            board.now += board.dt
        final[name] = wrap(board.get(K.POSE)[2] - math.radians(90))
    tolerance = math.radians(b.rotate.tolerance_deg)
    assert abs(final["calibrated"]) <= tolerance
    assert final["uncalibrated"] > final["calibrated"] + tolerance


def test_a_turn_beside_a_ball_steps_away_as_it_turns(settings):
    """A blue ball lies just off the body's front corner (the world's ball, held in the ball
    model): turning on the spot would sweep it. The turn steps away from it as it turns,
    the world's ball is never touched, and the turn still ends on its heading."""
    import py_trees

    from tests.behaviour_harness import model_balls
    from tests.sim_wheels import seen, sim_arena
    b = settings.behaviours
    world = sim_arena(settings, (("blue", 0.45 + 0.21, -0.19),))  # 4 mm off the corner's arc
    board = Board(wheels=world)
    board.plan(angles=(math.radians(-90), 0.0, 0.0, 0.0), targets=((1.5, 1.0),))
    model = model_balls(settings)
    model.model.new_track("blue", (0.66, -0.19), np.eye(2) * 1e-4, np.zeros((2, 2)), 0.0,
                          frames=10)  # seen before it came this near (the camera cannot now)
    rot = RotateRoughAngle(0, b.rotate, b.drive, b.arena)
    tree = py_trees.composites.Sequence("t", memory=False, children=[model, rot])
    frame = 0
    while rot.status != Status.SUCCESS and board.now < 6.0:
        board.set(K.OBSERVATION, seen(world, board.now, frame))
        frame += 1
        board.tick(tree)
    assert rot.status == Status.SUCCESS and rot.feedback_message == "facing the aim"
    for _ in range(30):  # it ended for the coast still to come: the wheels run down
        board.tick(model)
    assert not world.balls[0].touched  # (turning on the spot, the corner sweeps it)
    assert abs(wrap(world.pose[2] - rot.end)) < math.radians(5.0)


def test_a_turn_read_late_by_the_loop_stops_by_the_loops_delay_too(b, settings):
    """The pose a turn reads is two ticks old (the camera's latency and a tick: the loop's
    own delay, the world's). Told that delay, the turn's coast ends on the planned 90°;
    told none, its command ends that late and the world's robot turns past."""
    from tests.sim_wheels import sim_wheels
    lag_ticks, final = 2, {}
    late_s = lag_ticks / 30
    for told_s in (late_s, 0.0):
        told = dataclasses.replace(b.drive, response_time_s=0.15, latency_s=0.03,
                                   loop_delay_s=told_s)
        wheels = sim_wheels(settings, response_s=0.15, latency_s=0.03)
        board = Board(dt=1 / 30, drive=told, wheels=wheels)
        history = [tuple(wheels.pose)]

        def late_move(cmd, board=board, wheels=wheels, history=history):
            wheels.step(cmd, board.dt)
            history.append(tuple(wheels.pose))
            board.set(K.POSE, history[max(0, len(history) - 1 - lag_ticks)])
        board.move = late_move
        board.plan(angles=(math.radians(90), 0.0, 0.0, 0.0))
        _turn(board, RotateRoughAngle(0, b.rotate, told, b.arena))
        for _ in range(60):  # two seconds of STOP: the body coasts to rest
            wheels.step(MotionCommand(), board.dt)
        final[told_s] = wrap(wheels.pose[2] - math.radians(90))
    tolerance = math.radians(b.rotate.tolerance_deg)
    assert abs(final[late_s]) <= tolerance
    assert final[0.0] > tolerance  # past the planned heading, beyond the tolerance
