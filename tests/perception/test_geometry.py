"""The geometry helpers (perception/geometry.py)."""

from __future__ import annotations

import numpy as np
import pytest

from corral.perception.geometry import Pose2, from_frame


def test_pose2_compose_and_inverse_agree_with_the_frame_helpers():
    pose, step = Pose2(1.0, 2.0, 0.7), Pose2(0.3, -0.1, -0.2)
    moved = pose.compose(step)
    assert moved.xy == pytest.approx(from_frame(step.xy, pose.xy, pose.yaw))
    assert moved.yaw == pytest.approx(0.5)
    back = moved.compose(step.inverse())
    assert np.allclose(back, pose)
    assert pose.relative(pose.apply((0.4, 0.2))) == pytest.approx((0.4, 0.2))
