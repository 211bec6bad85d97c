"""The drive calibration's pure fit (behaviours/algorithms/calibrate_drive.py), on synthetic
moves."""

from __future__ import annotations

import math

import numpy as np
import pytest

from corral.behaviours.algorithms.calibrate_drive import (
    Mistake,
    dead_band,
    displacement,
    fit_drive,
    wiring_mistakes,
)
from corral.perception.geometry import Pose2
from tests.synthetic import DRIVE_SPEEDS, drive_moves


def test_the_fit_recovers_a_known_drive():
    rng = np.random.default_rng(1)
    speeds = (0.43, 0.57, math.radians(104.0))
    moves, samples = drive_moves(speeds, tau=0.2, dead=0.04, noise=0.3, rng=rng)
    fit = fit_drive(moves, samples, rest_s=0.8)
    assert fit.forward.speed == pytest.approx(0.43, rel=0.01)
    assert fit.left.speed == pytest.approx(0.57, rel=0.01)
    assert fit.turn.speed == pytest.approx(104.0, rel=0.01)
    assert fit.response_time_s == pytest.approx(0.2, rel=0.1)
    assert fit.dead_time_s == pytest.approx(0.04, abs=0.02)
    assert fit.forward.uncertainty < 0.01 and not fit.skipped


FULL = {"forward": 0.43, "left": 0.57, "turn": math.radians(104.0)}


def test_the_dead_time_is_never_negative_and_says_what_it_was():
    moves, samples = drive_moves(DRIVE_SPEEDS, tau=0.2, dead=0.0, noise=0.1,
                               rng=np.random.default_rng(3))
    fit = fit_drive(moves, samples, rest_s=0.8)
    early = [(t - 0.06, p) for t, p in samples]  # stamps 60 ms early: motion before command
    shifted = fit_drive(moves, early, rest_s=0.8)
    assert shifted.dead_time_s == 0.0
    assert shifted.raw_dead_time_s == pytest.approx(fit.raw_dead_time_s - 0.06, abs=0.011)
    assert shifted.raw_dead_time_s < 0


def test_a_forward_command_that_drifts_sideways_shows_in_the_coupling():
    mix = [[1.0, 0.06, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    moves, samples = drive_moves(DRIVE_SPEEDS, tau=0.2, dead=0.04, noise=0.1,
                               rng=np.random.default_rng(4), mix=mix)
    fit = fit_drive(moves, samples, rest_s=0.8)
    # the sideways drift, as a share of what the same command sideways would give
    assert fit.coupling[0][1] == pytest.approx(0.06, abs=0.01)
    assert fit.coupling[0][0] == pytest.approx(1.0, abs=0.02)
    assert abs(fit.coupling[1][0]) < 0.01 and abs(fit.coupling[2][1]) < 0.01


@pytest.mark.parametrize(("mix", "mistakes"), [
    ([[-1, 0, 0], [0, 1, 0], [0, 0, 1]], [Mistake("forward", "forward", -1)]),
    ([[1, 0, 0], [0, -1, 0], [0, 0, 1]], [Mistake("left", "left", -1)]),
    ([[1, 0, 0], [0, 1, 0], [0, 0, -1]], [Mistake("turn", "turn", -1)]),
    ([[0, 1, 0], [1, 0, 0], [0, 0, 1]], [Mistake("forward", "left", 1),
                                         Mistake("left", "forward", 1)]),
    ([[0, 0, 0], [0, 1, 0], [0, 0, 1]], [Mistake("forward", "none", 0)]),
    (None, []),
])
def test_wiring_mistakes_name_the_axis_and_where_it_went(mix, mistakes):
    moves, samples = drive_moves(DRIVE_SPEEDS, tau=0.2, dead=0.04, noise=0.3,
                               rng=np.random.default_rng(5), mix=mix)
    probes = [m for m in moves if abs(m.command) == 0.3]
    assert wiring_mistakes(probes, samples, 0.8, FULL) == mistakes


def test_the_dead_band_is_the_command_below_which_the_ramp_did_not_move():
    command = np.linspace(0.0, 0.2, 201)  # 0.2 over 4 s at 0.5 m/s: 5 m per unit command²
    travel = np.where(command > 0.06, 5.0 * (command ** 2 - 0.06 ** 2), 0.0)
    travel += np.random.default_rng(0).normal(0.0, 0.001, travel.shape)
    assert dead_band(command, travel, 0.005, 5.0) == pytest.approx(0.06, abs=0.005)
    assert dead_band(command, np.zeros_like(command), 0.005, 5.0) is None


def test_displacement_is_measured_in_the_axes_the_move_began_in():
    before = Pose2(1.6, 0.0, math.pi)
    after = before.compose(Pose2(0.2, -0.05, 0.1))
    assert displacement(before, after, "forward") == pytest.approx(0.2)
    assert displacement(before, after, "left") == pytest.approx(-0.05)
    assert displacement(before, after, "turn") == pytest.approx(0.1)
