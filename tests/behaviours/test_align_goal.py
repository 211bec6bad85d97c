"""AlignToGoal and AtBasket alone (behaviours/align_goal.py): squaring up, the final approach."""

from __future__ import annotations

import dataclasses

import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.align_goal import AlignToGoal, AtBasket
from corral.transport.codec import MotionCommand


def test_align_fails_without_green(b, board):
    assert board.tick(AlignToGoal(b.align, b.drive, b.arena))[0] == Status.FAILURE


def test_align_far_moves_toward_the_square_hand_off_facing_the_middle(b, board):
    """Far off and seeing the basket's line skewed (its right end farther): the square
    hand-off point lies handoff_m out along the line's normal, to the right of the middle
    here, so the body strafes right while it closes in and turns to keep the middle ahead
    (on the left): moving off the heading, faster than straight ahead, within the view."""
    align = AlignToGoal(b.align, b.drive, b.arena)
    board.see(green=[(2.0, 0.5), (2.4, -0.2)])
    cmd = board.tick(align)[1]
    assert cmd.forward == b.align.far_speed and cmd.left < 0 and cmd.turn > 0
    import math
    assert math.degrees(math.atan2(-cmd.left, cmd.forward)) <= b.align.far_within_deg + 1e-6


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
    run_on = b.drive.run_on_s()  # the body runs on after the stop: one account of it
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
                                   - b.drive.run_on_s()) / board.dt, abs=1.01)


def test_align_with_one_green_ball_aims_beside_it(b, board):
    align = AlignToGoal(b.align, b.drive, b.arena)
    board.see(green=[(1.0, 0.6)])  # the right-hand ball is out of view
    cmd = board.tick(align)[1]
    assert cmd.forward > 0 and cmd.turn > 0  # toward the basket's middle, 0.3 m right of it
    board.see(green=[(1.0, 0.1)])
    assert board.tick(align)[1].turn < 0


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


def test_at_basket_once_the_final_approach_is_driven(board):
    at_basket = AtBasket()
    for left, status in ((None, Status.FAILURE), (0.4, Status.FAILURE), (0.0, Status.SUCCESS)):
        board.set(K.FINAL_LEFT, left)
        assert board.tick(at_basket) == (status, MotionCommand())


def _home_in(settings, skew_deg=7.0, off_m=0.09, x_m=1.45, **align_changes
             ) -> tuple[list[float], object]:
    """AlignToGoal drives the simulator's robot in from ``x_m``, ``skew_deg`` skewed and
    ``off_m`` off the basket's middle; the true forward speed each tick, and the world at
    the end."""
    import math

    from tests.behaviour_harness import Board
    from tests.sim_wheels import seen, sim_arena
    b = settings.behaviours
    align = dataclasses.replace(b.align, **align_changes)
    world = sim_arena(settings, (), start=(x_m, off_m, math.pi - math.radians(skew_deg)))
    board = Board(wheels=world)
    node, speeds, frame = AlignToGoal(align, b.drive, b.arena), [], 0
    while node.status != Status.SUCCESS and board.now < 10.0:
        board.set(K.OBSERVATION, seen(world, board.now, frame))
        frame += 1
        board.tick(node)
        speeds.append(world.vel[0])
    assert node.status == Status.SUCCESS
    return speeds, world


def test_the_final_approach_arrives_square_on_the_green_balls_without_a_stop(settings):
    """Skewed and off the middle inside the hand-off, it squares up and centres while it
    closes in (the simulator's wheels, its lag): the body never slows below half its speed
    from the moment it is up to speed to the end of the final approach, and it arrives
    square and centred on the two green balls. Told to stop for it (square_on_way 0, and no
    far phase that squares it on the way: far_m beyond it), an approach more skewed stands
    still to square up."""
    import math

    from corral.perception.geometry import wrap
    b = settings.behaviours
    top = b.align.approach_speed * b.drive.forward_full_mps
    speeds, world = _home_in(settings)
    moving = speeds[next(i for i, v in enumerate(speeds) if v > 0.9 * top):]
    assert min(moving) > 0.5 * top  # no stop on the way in
    x, y, yaw = world.pose
    assert abs(wrap(yaw - math.pi)) <= math.radians(b.align.square_tolerance_deg + 1.0)
    assert abs(y) <= b.align.centre_tolerance_m + 0.02
    assert x < 0.45 + b.align.final_range_m  # it reached the basket
    stopping, _ = _home_in(settings, skew_deg=20.0, off_m=0.25, square_on_way=0.0, far_m=2.0)
    assert min(stopping[next(i for i, v in enumerate(stopping) if v > 0.9 * top):]) < 0.1 * top


def test_squaring_on_the_way_in_keeps_the_approach_from_slowing_to_square_up(settings):
    """Inside the far phase already (0.9 m from the green balls), 10° skewed: with
    ``square_on_way`` the final approach begins while the corrections still settle in view,
    and the body never falls to half its speed; told to stop for it (0), the same approach
    slows below half its speed to square up first."""
    b = settings.behaviours
    top = b.align.approach_speed * b.drive.forward_full_mps

    def slowest(**changes) -> float:
        speeds, _ = _home_in(settings, skew_deg=10.0, off_m=0.03, x_m=0.95, **changes)
        return min(speeds[next(i for i, v in enumerate(speeds) if v > 0.9 * top):]) / top
    assert slowest() > 0.55
    assert slowest(square_on_way=0.0) < 0.5

