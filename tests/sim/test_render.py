"""The RGB-D renderer (sim/render.py) against the pinhole model."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from corral.perception.geometry import project, robot_to_camera
from corral.sim.render import Renderer, RenderNoise, SceneBall


def test_renderer_draws_a_ball_where_the_pinhole_model_says(settings):
    cam = settings.camera
    r = Renderer(cam.intrinsics, cam.mounting, (5.0, 3.0), 0.25, 0.036, 0.001,
                 RenderNoise(0.0, 0.0, 0.2, 1), seed=0)
    for bx, by in [(1.5, 0.0), (2.5, 0.6), (3.5, -0.8)]:
        color, depth = r.render((0.0, 0.0, 0.0), [SceneBall(bx, by, "blue")],
                                np.random.default_rng(0))
        centre_c = robot_to_camera(np.array([[bx, by, 0.036]]), cam.mounting)
        u, v = project(cam.intrinsics, centre_c)[0]
        hsv = cv2.cvtColor(color, cv2.COLOR_BGR2HSV)
        mask = cv2.inRange(hsv, (100, 126, 60), (121, 255, 255))
        m = cv2.moments(mask, binaryImage=True)
        cu, cv_ = m["m10"] / m["m00"], m["m01"] / m["m00"]
        assert math.hypot(cu - u, cv_ - v) < 1.5  # the disc is where the model puts it
        radius = math.sqrt(m["m00"] / math.pi)
        assert radius == pytest.approx(cam.fx * 0.036 / np.linalg.norm(centre_c), rel=0.15)
        # depth at the centre pixel is the ball's nearest surface
        ray = np.array([(u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0])
        surface_z = (np.linalg.norm(centre_c) - 0.036) / np.linalg.norm(ray)
        assert depth[int(round(v)), int(round(u))] * 0.001 == pytest.approx(surface_z, abs=0.01)
