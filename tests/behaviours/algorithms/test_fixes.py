"""The pure parts of localisation (behaviours/algorithms/fixes.py): the pose fit and the gain
learner."""

from __future__ import annotations

import pytest

from corral.behaviours.algorithms.fixes import fit_pose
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
