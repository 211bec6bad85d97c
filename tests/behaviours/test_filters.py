"""The command filters (behaviours/filters.py): KeepOffRed, KeepOffWalls, SlowNearRed."""

from __future__ import annotations

import dataclasses

import pytest

from corral.behaviours import blackboard as K
from corral.behaviours.filters import KeepOffRed, SlowNearRed
from corral.transport.codec import MotionCommand


def test_keep_off_red_takes_out_only_the_motion_toward_a_ball_beside_the_body(b):
    from corral.behaviours.filters import KeepOffRed
    keep = KeepOffRed(b.avoid, b.arena)
    beside = {K.RED_MEMORY: ((0.0, b.arena.body_width_m / 2 + 0.05),)}  # at the left flank
    out = keep(MotionCommand(forward=0.6, left=0.4, turn=0.2), beside)
    assert out == MotionCommand(forward=0.6, left=0.0, turn=0.2)  # forward and turn stay
    assert keep(MotionCommand(left=-0.4), beside) == MotionCommand(left=-0.4)  # away: kept
    far = {K.RED_MEMORY: ((0.0, b.arena.body_width_m / 2 + b.avoid.keep_off_m + 0.01),)}
    assert keep(MotionCommand(left=0.4), far) == MotionCommand(left=0.4)


def test_keep_off_walls_takes_out_motion_toward_a_near_wall(b):
    from corral.behaviours.filters import KeepOffWalls
    keep = KeepOffWalls(b.arena, b.drive)
    pose = (2.5, b.arena.width_m / 2 - b.arena.body_width_m / 2 - 0.02, 0.0)
    cmd = keep(MotionCommand(forward=0.4, left=0.5, turn=0.1), {K.POSE: pose})
    assert cmd.forward == pytest.approx(0.4) and cmd.turn == 0.1
    assert cmd.left == pytest.approx(-b.arena.push_off)  # no longer toward it: eased away


def test_keep_off_walls_leaves_room_for_the_run_on_at_speed(b):
    """Outside the margin, but nearer than the body runs on at full speed toward the wall:
    the motion toward it goes (no easing away: it is not inside the margin); at a crawl,
    it stays."""
    from corral.behaviours.filters import KeepOffWalls
    keep = KeepOffWalls(b.arena, b.drive)
    run_on = b.drive.lateral_full_mps * b.drive.run_on_s()
    gap = b.arena.wall_margin_m + run_on / 2
    pose = (2.5, b.arena.width_m / 2 - b.arena.body_width_m / 2 - gap, 0.0)
    fast = keep(MotionCommand(forward=0.5, left=1.0), {K.POSE: pose})
    assert fast.left == pytest.approx(0.0) and fast.forward == pytest.approx(0.5)
    slow = MotionCommand(forward=0.5, left=0.1)
    assert keep(slow, {K.POSE: pose}) is slow
    away = MotionCommand(forward=0.5, left=-1.0)
    assert keep(away, {K.POSE: pose}) is away


def test_keep_off_walls_trusts_a_ball_seen_beyond_the_believed_wall(b, board):
    """The pose says a wall is just to the left, but a green ball stands 1 m to the left:
    the pose is wrong, and the motion toward the goal the camera shows is left in."""
    from corral.behaviours.filters import KeepOffWalls
    keep = KeepOffWalls(b.arena, b.drive)
    pose = (2.5, b.arena.width_m / 2 - b.arena.body_width_m / 2 - 0.02, 0.0)
    cmd = MotionCommand(forward=0.1, left=0.5)
    board.see(green=[(0.3, 1.0)])
    assert keep(cmd, {K.POSE: pose, K.OBSERVATION: board.get(K.OBSERVATION)}) is cmd
    board.see(green=[(0.3, -1.0)])  # on the other side: the wall may well be there
    assert keep(cmd, {K.POSE: pose, K.OBSERVATION: board.get(K.OBSERVATION)}).left < 0


def test_keep_off_walls_leaves_commands_alone_in_the_open(b):
    from corral.behaviours.filters import KeepOffWalls
    keep = KeepOffWalls(b.arena, b.drive)
    cmd = MotionCommand(forward=0.6, left=-0.3)
    assert keep(cmd, {K.POSE: (2.5, 0.0, 1.0)}) is cmd


@pytest.mark.parametrize(("red", "capped"), [
    ((0.95, 0.1), True),   # ahead, near the path: capped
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


def _slow_wheels(b, settings, start):
    """The simulator's robot on wheels of 0.35 s response and 0.10 s command latency, at
    ``start``, and that drive as calibrated."""
    import dataclasses

    from tests.sim_wheels import sim_wheels
    return (sim_wheels(settings, response_s=0.35, latency_s=0.10, start=start),
            dataclasses.replace(b.drive, response_time_s=0.35, latency_s=0.10))


def _drive_at(board, keep, cmd, values, ticks=90):
    """``cmd`` through ``keep`` each tick for ``ticks`` ticks, the body on the true wheels."""
    for _ in range(ticks):
        board.move(keep(cmd, {**values(), K.POSE: board.get(K.POSE)}))
        board.now += board.dt
    return board.get(K.POSE)


def test_a_stop_before_a_wall_lands_short_of_it_on_slow_wheels(b, settings):
    """Full speed at the end wall on 0.35 s wheels: told its drive, KeepOffWalls takes the
    motion out where the run-on ends short of the wall; told 0.15 s wheels, the body runs
    on nearer the wall (a wall hit, with the margin and wheels any slower)."""
    from corral.behaviours.filters import KeepOffWalls
    from tests.behaviour_harness import Board
    front = b.arena.body_length_m / 2
    gaps = {}
    for name in ("calibrated", "uncalibrated"):
        wheels, calibrated = _slow_wheels(b, settings, (3.5, 0.0, 0.0))
        told = calibrated if name == "calibrated" else b.drive
        board = Board(drive=told, wheels=wheels)
        x = _drive_at(board, KeepOffWalls(b.arena, told), MotionCommand(forward=1.0),
                      dict)[0]
        gaps[name] = b.arena.length_m - (x + front)
    assert gaps["calibrated"] >= b.arena.wall_margin_m  # short of the wall by its margin
    assert gaps["uncalibrated"] < gaps["calibrated"] - 0.04


def test_a_stop_before_a_red_ball_lands_short_of_it_on_slow_wheels(b, settings):
    """Sideways at full speed toward a red ball beside the body on 0.35 s wheels: told its
    drive, KeepOffRed stops the body with the ball still off its flank; told nothing of the
    lag, the body runs on into it."""
    from corral.perception.geometry import to_frame
    from tests.behaviour_harness import Board
    flank = b.arena.body_width_m / 2
    red = (2.0, 0.6)
    gaps = {}
    for name in ("calibrated", "uncalibrated"):
        wheels, calibrated = _slow_wheels(b, settings, (2.0, 0.0, 0.0))
        told = calibrated if name == "calibrated" else None
        board = Board(drive=calibrated, wheels=wheels)

        def memory(board=board):
            pose = board.get(K.POSE)
            return {K.RED_MEMORY: (to_frame(red, pose[:2], pose[2]),)}
        y = _drive_at(board, KeepOffRed(b.avoid, b.arena, told), MotionCommand(left=1.0),
                      memory)[1]
        gaps[name] = red[1] - (y + flank)  # from the flank to the ball's centre
    ball_radius = 0.0375
    assert gaps["calibrated"] > ball_radius + 0.02
    assert gaps["uncalibrated"] < ball_radius  # touched


def test_the_wall_gap_widens_with_the_pose_s_sigma_toward_the_wall(b):
    """The same place and command: sure of its pose, the body may close on the wall; unsure
    (σ 5 cm toward it), the motion toward it is taken out 2σ sooner; unsure only along the
    wall, nothing changes."""
    from corral.behaviours.filters import KeepOffWalls
    keep = KeepOffWalls(b.arena, b.drive, b.margins)
    gap = b.arena.wall_margin_m + 0.05  # outside the base margin, a slow sideways creep
    pose = (2.5, b.arena.width_m / 2 - b.arena.body_width_m / 2 - gap, 0.0)
    cmd = MotionCommand(left=0.05)
    sure = ((1e-6, 0.0, 0.0), (0.0, 1e-6, 0.0), (0.0, 0.0, 1e-6))
    across = ((1e-6, 0.0, 0.0), (0.0, 0.05 ** 2, 0.0), (0.0, 0.0, 1e-6))
    along = ((0.05 ** 2, 0.0, 0.0), (0.0, 1e-6, 0.0), (0.0, 0.0, 1e-6))
    assert keep(cmd, {K.POSE: pose, K.POSE_COV: sure}) is cmd
    assert keep(cmd, {K.POSE: pose, K.POSE_COV: along}) is cmd
    assert keep(cmd, {K.POSE: pose, K.POSE_COV: across}).left <= 0.0
    assert b.margins.extra(across, (0.0, 1.0)) == pytest.approx(b.margins.sigmas * 0.05)
    huge = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))  # lost: the cap holds
    assert b.margins.extra(huge) == pytest.approx(b.margins.sigmas * b.margins.cap_m)


def _brake_toward_red(settings, response_s: float, latency_s: float) -> tuple[float, float]:
    """Full ahead at a red ball 2.5 m ahead in the path, through "Slow near red balls", on
    the simulator's wheels with this lag (the controller calibrated to it): how far ahead
    the ball was when the cap began, and the true speed where the dodge would trigger."""
    import dataclasses

    from corral.behaviours.algorithms.lanes import nearest_in
    from tests.sim_wheels import sim_wheels
    b = settings.behaviours
    drive = dataclasses.replace(b.drive, response_time_s=response_s, latency_s=latency_s)
    world = sim_wheels(settings, response_s=response_s, latency_s=latency_s)
    slow, red = SlowNearRed(b.avoid, drive), (0.45 + 2.5, 0.1)
    sent, began, at_trigger, dt = MotionCommand(), None, None, 1 / 30
    while at_trigger is None:
        ahead = (red[0] - world.pose[0], red[1] - world.pose[1])
        values = {K.RED_MEMORY: (ahead,), K.SENT: sent, K.DRIVE_GAINS: (1.0, 1.0, 1.0),
                  K.RESPONSE_ERROR: 0.0}
        sent = slow(MotionCommand(forward=1.0), values)
        if sent.forward < 1.0 and began is None:
            began = ahead[0]
        if nearest_in((ahead,), b.avoid, b.avoid.band_m) is not None:  # a dodge begins here
            at_trigger = world.vel[0]
        world.step(sent, dt)
    assert began is not None
    return began, at_trigger


def test_the_braking_point_near_a_red_ball_moves_with_the_wheels_lag(settings):
    """Lazy wheels (0.45 s, 0.12 s late) begin braking for a red ball ahead farther out than
    brisk ones (0.15 s, 0.03 s): each where the simulator's wheels, at the speed sent, come
    down to the capped speed, within a tenth of what they shed, just where the dodge would
    begin (``avoid.slow_lead_m`` before it), and no sooner."""
    b = settings.behaviours
    brisk, lazy = _brake_toward_red(settings, 0.15, 0.03), _brake_toward_red(settings, 0.45, 0.12)
    shed = (1.0 - b.avoid.slow_forward) * b.drive.forward_full_mps
    assert lazy[0] > brisk[0] + 0.2  # the braking point moved out with the lag
    capped = b.avoid.slow_forward * b.drive.forward_full_mps
    for _, speed in (brisk, lazy):
        assert speed <= capped + 0.1 * shed
    lead = dataclasses.replace(b.avoid, slow_lead_m=0.0)  # braking with no lead: the wheels
    no_lead = dataclasses.replace(settings, behaviours=dataclasses.replace(b, avoid=lead))
    for lag in ((0.15, 0.03), (0.45, 0.12)):  # are down to the cap, within a tenth and not
        speed = _brake_toward_red(no_lead, *lag)[1]  # much below: no braking wasted
        assert capped + 0.02 * shed <= speed <= capped + 0.1 * shed
