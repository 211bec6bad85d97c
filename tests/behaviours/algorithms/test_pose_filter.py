"""The pose filter alone (behaviours/algorithms/pose_filter.py): an EKF over the pose and drive."""

from __future__ import annotations

import math

import numpy as np
import pytest

from corral.behaviours.algorithms.pose_filter import (
    DRIFT,
    GF,
    RESPONSE,
    YAW,
    PoseFilter,
    observe,
    transition,
)
from corral.perception.geometry import Pose2, sigma_max, to_frame, within_sigmas


@pytest.fixture
def noise(b):
    return b.localise.noise(b.drive)


def _area(cov):
    return cov[0][0] * cov[1][1] - cov[0][1] ** 2


def test_prediction_moves_the_mean_and_grows_the_covariance(noise):
    f = PoseFilter(Pose2(1.0, 0.0, 0.0), noise)
    sigmas = [sigma_max(f.cov)]
    for _ in range(30):  # 1 m ahead, then 1 m to the left, at gain 1
        f.predict((1 / 30, 0.0, 0.0), 1 / 30, 1 / 30)
        sigmas.append(sigma_max(f.cov))
    for _ in range(30):
        f.predict((0.0, 1 / 30, 0.0), 1 / 30, 1 / 30)
        sigmas.append(sigma_max(f.cov))
    assert f.pose == pytest.approx((2.0, 1.0, 0.0), abs=1e-9)
    assert all(b > a for a, b in zip(sigmas, sigmas[1:], strict=False))
    # the gains are unsure by gain_sigma: 1 m of travel is unsure by about that much
    assert sigma_max(f.cov) > noise.gain_sigma * 0.9


def test_a_fix_shrinks_the_covariance_and_pulls_the_pose_to_the_landmark(noise):
    truth = Pose2(2.0, 0.5, 0.3)
    f = PoseFilter(Pose2(2.0, 0.5, 0.3), noise)
    for _ in range(60):
        f.predict((0.0, 0.0, 0.0), 1 / 30, 1 / 30)
    f.x[:2] += (0.08, -0.05)  # the pose drifted 9 cm, within its doubt
    f.P[:2, :2] += np.eye(2) * 0.08 ** 2
    before = f.cov
    marks = [(3.5, 0.0), (3.0, 1.5)]
    for _ in range(10):
        for m in marks:
            f.update(to_frame(m, truth[:2], truth[2]), m, 0.03)
    assert _area(f.cov) < 0.2 * _area(before)
    assert math.dist(f.pose[:2], truth[:2]) < 0.02
    assert within_sigmas(f.cov, (truth[0] - f.pose[0], truth[1] - f.pose[1]), 3.0)


def test_the_lateral_gain_is_learned_on_a_robot_whose_lateral_axis_is_off(noise):
    """The robot truly moves 20 % less sideways than calibrated, forward as calibrated:
    sideways legs between sightings of two landmarks teach the filter a lateral gain near
    0.8, and the forward gain stays near 1."""
    marks = [(3.0, 1.0), (3.0, -1.0), (1.0, 1.3)]
    truth = [1.0, 0.0, 0.0]
    f = PoseFilter(Pose2(*truth), noise)
    for leg in range(8):
        forward, left = (0.0, 0.4 * (-1) ** (leg // 2)) if leg % 2 == 0 else (0.2, 0.0)
        for _ in range(45):  # 1.5 s a leg, 1/30 s a tick
            dt = 1 / 30
            f.predict((forward * dt, left * dt, 0.0), dt, dt)
            truth = [truth[0] + forward * dt, truth[1] + 0.8 * left * dt, 0.0]
            for m in marks:
                f.update(to_frame(m, truth[:2], truth[2]), m, 0.03)
    assert f.gains[1] == pytest.approx(0.8, abs=0.05)
    assert f.gains[0] == pytest.approx(1.0, abs=0.08)


def test_landmarks_agreeing_far_off_an_overconfident_pose_make_it_doubt(noise):
    f = PoseFilter(Pose2(1.0, 0.0, 0.0), noise)
    f.doubt(Pose2(0.4, 0.0, 0.0), 4.0)  # 0.4 m off a pose the filter holds to 2 cm
    assert sigma_max(f.cov) == pytest.approx(0.4 / 4.0, rel=0.05)
    small = sigma_max(f.cov)
    f.doubt(Pose2(0.01, 0.0, 0.0), 4.0)  # within its doubt already: nothing changes
    assert sigma_max(f.cov) == small


def _numeric_jacobian(f, x, eps=1e-7):
    base = f(x)
    columns = []
    for i in range(len(x)):
        moved = x.copy()
        moved[i] += eps
        columns.append((f(moved) - base) / eps)
    return np.array(columns).T


@pytest.mark.parametrize("seed", range(6))
def test_the_prediction_s_jacobian_is_the_transition_s_own(seed):
    """F against finite differences of the transition, the response error acting through
    the odometry's own sensitivity (``per_response``), turn included: the response error
    also turns the direction of the step, through the mid-step heading."""
    rng = np.random.default_rng(seed)
    x = np.array([*rng.uniform(-2, 2, 2), rng.uniform(-3, 3), *rng.uniform(0.7, 1.3, 3),
                  rng.uniform(-0.05, 0.05), rng.uniform(-0.1, 0.2)])
    odo = tuple(rng.uniform(-0.03, 0.03, 3))
    per_response = tuple(rng.uniform(-0.2, 0.2, 3))
    moving_s = 1 / 30

    def step(state):
        shift = state[RESPONSE] - x[RESPONSE]  # the odometry at that response error
        at = tuple(o + p * shift for o, p in zip(odo, per_response, strict=True))
        after = transition(state, at, moving_s, per_response)[0]
        after[YAW] = x[YAW] + (after[YAW] - x[YAW] + math.pi) % (2 * math.pi) - math.pi
        return after
    _, F = transition(x, odo, moving_s, per_response)
    assert F == pytest.approx(_numeric_jacobian(step, x), abs=1e-5)


@pytest.mark.parametrize("seed", range(4))
def test_a_landmark_s_jacobian_is_the_view_s_own(seed):
    rng = np.random.default_rng(seed)
    x = np.array([*rng.uniform(0, 4, 2), rng.uniform(-3, 3), 1.0, 1.0, 1.0, 0.0, 0.0])
    mark = tuple(rng.uniform(0, 5, 2))
    _, H = observe(x, mark)
    assert H == pytest.approx(_numeric_jacobian(lambda s: observe(s, mark)[0], x), abs=1e-5)


def test_every_state_gets_process_noise_so_none_freezes(noise):
    """A drift and a response error made sure by an early fix grow unsure again while the
    robot moves: a wrong early fix can be unlearned."""
    f = PoseFilter(Pose2(1.0, 0.0, 0.0), noise)
    f.P[DRIFT, DRIFT], f.P[RESPONSE, RESPONSE] = 1e-10, 1e-10
    for _ in range(300):  # ten seconds driving
        f.predict((0.01, 0.0, 0.01), 1 / 30, 1 / 30)
    assert f.P[DRIFT, DRIFT] == pytest.approx(math.radians(noise.drift_walk_deg_s) ** 2 * 10,
                                              rel=0.05)
    assert f.P[RESPONSE, RESPONSE] == pytest.approx(noise.response_walk_s ** 2 * 10, rel=0.05)
    assert all(f.P[i, i] > 0 for i in range(8))


def test_the_gains_and_response_priors_are_the_calibration_s_own(b):
    """A drive calibrated to 3 % and 0.02 s starts the filter that sure; the default drive
    (not calibrated: the spread of robots) starts it as unsure as that."""
    import dataclasses
    sure = dataclasses.replace(b.drive, gain_sigma=0.03, response_sigma_s=0.02)
    f = PoseFilter(Pose2(1.0, 0.0, 0.0), b.localise.noise(sure))
    assert f.gains_sigma == pytest.approx((0.03, 0.03, 0.03))
    assert f.P[RESPONSE, RESPONSE] == pytest.approx(0.02 ** 2)
    wide = PoseFilter(Pose2(1.0, 0.0, 0.0), b.localise.noise(b.drive))
    assert wide.P[GF, GF] == pytest.approx(b.drive.gain_sigma ** 2)
