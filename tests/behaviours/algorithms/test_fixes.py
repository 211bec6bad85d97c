"""The pure parts of localisation (behaviours/algorithms/fixes.py): the pose fit and the gain
learner."""

from __future__ import annotations

import math

import pytest

from corral.behaviours.algorithms.fixes import GainLearner, fit_pose
from corral.perception.geometry import Pose2, to_frame


def test_fit_pose_recovers_a_known_pose_from_spread_landmarks():
    truth = Pose2(1.2, -0.4, 0.3)
    world = [(2.0, 0.5), (3.0, -1.0), (1.5, 1.2)]
    pairs = [(to_frame(q, truth.xy, truth.yaw), q, 1.0) for q in world]
    fit = fit_pose(pairs, yaw=0.0, min_spread_m=0.3)
    assert fit == pytest.approx(truth, abs=1e-9)


def test_fit_pose_keeps_the_heading_with_landmarks_too_close_together():
    truth = Pose2(1.0, 0.0, 0.2)
    world = [(2.0, 0.0), (2.05, 0.0)]
    pairs = [(to_frame(q, truth.xy, truth.yaw), q, 1.0) for q in world]
    fit = fit_pose(pairs, yaw=0.2, min_spread_m=0.3)
    assert fit.yaw == 0.2 and fit.xy == pytest.approx(truth.xy, abs=1e-9)


def test_gain_learner_learns_a_turn_gain_from_two_good_fixes(settings):
    localise = settings.behaviours.localise
    learner = GainLearner(localise)
    learner.good_fix(Pose2(1.0, 0.0, 0.0))
    yaw, true_gain = 0.0, 1.2
    for _ in range(100):  # 90° commanded at gain 1, in place
        learner.step(0.0, 0.0, math.radians(0.9), yaw, 0.0)
        yaw += true_gain * math.radians(0.9)
    learner.good_fix(Pose2(1.0, 0.0, yaw))
    assert learner.gains[2] == pytest.approx(true_gain, rel=1e-6)
    assert learner.gains[:2] == (1.0, 1.0)  # no travel: nothing learned of the others


def test_gain_learner_learns_the_forward_gain_from_travel(settings):
    learner = GainLearner(settings.behaviours.localise)
    learner.good_fix(Pose2(1.0, 0.0, 0.0))
    for _ in range(10):
        learner.step(0.1, 0.0, 0.0, 0.0, 0.2)  # 1 m told at gain 1, straight ahead
    learner.good_fix(Pose2(1.9, 0.0, 0.0))  # the fixes show 0.9 m
    assert learner.gains[0] == pytest.approx(0.9, rel=1e-6)


def test_gain_learner_ignores_a_window_no_gain_explains(settings):
    """Pushing against a wall: the commands said 1 m, the fixes show none."""
    learner = GainLearner(settings.behaviours.localise)
    learner.good_fix(Pose2(1.0, 0.0, 0.0))
    for _ in range(10):
        learner.step(0.1, 0.0, 0.0, 0.0, 0.2)
    learner.good_fix(Pose2(1.0, 0.0, 0.0))
    assert learner.gains == (1.0, 1.0, 1.0)
