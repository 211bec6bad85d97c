"""The command filters together: no filter's correction carries the body into what another
keeps it off (behaviours/filters.py, algorithms/limits.py, the runner's apply_filters).

Each pair that can meet is set where, applied one after another, the second undoes the
first; solved together, the command keeps both.
"""

from __future__ import annotations

import math

import pytest

from corral.behaviours import blackboard as K
from corral.behaviours.filters import KeepOffRed, KeepOffWalls, SlowNearRed
from corral.transport.codec import MotionCommand
from corral.trees.mission import command_filters
from corral.trees.runner import apply_filters

SURE = ((1e-6, 0.0, 0.0), (0.0, 1e-6, 0.0), (0.0, 0.0, 1e-6))


def _values(pose, reds=(), releasing=False, cov=SURE):
    return {K.RED_MEMORY: tuple(reds), K.POSE: pose, K.POSE_COV: cov, K.OBSERVATION: None,
            K.RESPONSE_ERROR: 0.0, K.RELEASING: releasing}


def _one_after_another(filters, cmd, values):
    for f in filters:
        cmd = f(cmd, values)
    return cmd


def _toward(cmd, b, red):
    """The command's speed toward a red ball at body-frame ``red`` (command units)."""
    from corral.perception.geometry import nearest_on_box
    half = (b.arena.body_length_m / 2, b.arena.body_width_m / 2)
    qx, qy = nearest_on_box(red, *half)
    d = math.hypot(red[0] - qx, red[1] - qy)
    return cmd.forward * (red[0] - qx) / d + cmd.left * (red[1] - qy) / d


def test_taking_out_the_motion_toward_a_wall_does_not_turn_it_into_a_red_ball(settings, b):
    """Inside the left wall's margin, a red ball ahead on the right by the outline: the
    wanted forward-left keeps off the ball; one after another, the wall takes out the left
    and pushes right, into the ball. Together: neither toward the ball nor the wall."""
    half_w = b.arena.body_width_m / 2
    pose = (2.5, b.arena.width_m / 2 - half_w - 0.05, 0.0)
    red = (0.25, -0.2)
    values, cmd = _values(pose, [red]), MotionCommand(forward=0.5, left=0.6)
    filters = command_filters(settings)
    assert _toward(cmd, b, red) < 0  # the wanted motion keeps off the ball
    assert _toward(_one_after_another(filters, cmd, values), b, red) > 0.1  # the defect
    out, names = apply_filters(filters, cmd, values.get)
    assert _toward(out, b, red) <= 1e-9 and out.left <= 1e-9
    assert "Keep off the walls" in names


def test_taking_out_the_motion_toward_a_red_ball_keeps_the_cap_near_one_ahead(settings, b):
    """A red ball behind on the left by the outline, another ahead in the slow band: at the
    cap, forward-left; one after another, taking out the motion toward the ball behind
    raises the forward speed past the cap. Together: both kept."""
    behind, ahead = (-0.25, 0.2), (0.8, 0.0)
    values, cmd = _values((2.5, 0.0, 0.0), [behind, ahead]), MotionCommand(forward=0.5, left=0.7)
    filters = [SlowNearRed(b.avoid), KeepOffRed(b.avoid, b.arena, b.drive)]
    assert _one_after_another(filters, cmd, values).forward > b.avoid.slow_forward + 0.05
    out, names = apply_filters(filters, cmd, values.get)
    assert out.forward <= b.avoid.slow_forward + 1e-9 and _toward(out, b, behind) <= 1e-9
    assert names == ["Keep off red balls"]


def test_the_push_off_a_wall_does_not_break_the_cap_near_a_red_ball(settings, b):
    """Inside the basket wall's margin, facing the arena, a red ball ahead: a push away from
    the wall (forward) put on top of the forward wanted would break the cap; together, the
    push is what the cap leaves room for."""
    pose = (b.arena.body_length_m / 2 + 0.05, 0.0, 0.0)
    values, cmd = _values(pose, [(0.8, 0.0)]), MotionCommand(forward=0.45)
    filters = [SlowNearRed(b.avoid), KeepOffWalls(b.arena, b.drive, b.margins)]
    assert cmd.forward + b.arena.push_off > b.avoid.slow_forward
    out, _ = apply_filters(filters, cmd, values.get)
    assert b.arena.push_off <= out.forward <= b.avoid.slow_forward + 1e-9


def test_pinned_between_a_wall_and_a_red_ball_it_stands_rather_than_go_into_either(settings, b):
    """Inside the left wall's margin with a red ball on the right flank: the push off the
    wall would go into the ball; the hard limits hold and the soft push gives way."""
    half_w = b.arena.body_width_m / 2
    pose = (2.5, b.arena.width_m / 2 - half_w - 0.05, 0.0)
    red = (0.0, -half_w - 0.05)
    values = _values(pose, [red])
    out, _ = apply_filters(command_filters(settings), MotionCommand(left=-0.3, turn=0.2),
                           values.get)
    assert out.left == pytest.approx(0.0, abs=1e-9) and out.turn == 0.2


def test_release_pushes_in_to_the_basket_wall_with_an_unsure_pose(b):
    """σ 10 cm toward the basket wall: the wall's margin alone (base plus 2σ) lies beyond
    where Release lets go, and the push-in would end on its time limit short of the basket;
    while Release runs, the wall lets it in, and the front reaches ``front_within_m``."""
    import dataclasses

    from corral.behaviours.release import Release
    from tests.behaviour_harness import Board
    unsure = ((0.1 ** 2, 0.0, 0.0), (0.0, 1e-6, 0.0), (0.0, 0.0, 1e-6))
    keep = KeepOffWalls(b.arena, b.drive, b.margins, b.release)
    assert b.arena.wall_margin_m + b.margins.extra(unsure, (1.0, 0.0)) > b.release.front_within_m
    for releasing in (True, False):
        board = Board(drive=dataclasses.replace(b.drive, response_time_s=0.0, latency_s=0.0))
        board.set(K.POSE, (0.5, 0.0, math.pi))  # facing the basket, the front 0.3 m off it
        board.set(K.LIFTED_AT, board.now - b.release.lift_s)
        board.set(K.SENT, MotionCommand(forward=1.0, lift=1.0))
        release = Release(b.release, b.arena)
        while release.status != release.status.SUCCESS:
            board.set(K.CLOCK, board.now)
            release.tick_once()
            cmd = board.get(K.COMMAND)
            values = {**_values(board.get(K.POSE), cov=unsure),
                      K.RELEASING: releasing and board.get(K.RELEASING)}
            cmd = keep(cmd, values)
            board.set(K.SENT, cmd)
            board.move(cmd)
            board.now += board.dt
            if release.reached is not None:
                break
        reach = release.reached - release.lifted
        if releasing:
            assert release.at_wall() and reach < b.release.reach_max_s - 0.1
        else:  # the defect: held off the basket, it lets go on its time limit
            assert not release.at_wall() and reach >= b.release.reach_max_s - 1e-9
