"""Annotated images: what the detector saw, drawn on the colour frame for a person to check."""

from __future__ import annotations

import cv2
import numpy as np

from corral.perception.frame import Frame, Mounting
from corral.perception.geometry import project, robot_to_camera
from corral.perception.observation import Observation

DRAW_BGR = {"blue": (255, 160, 0), "red": (0, 0, 255), "green": (0, 200, 0)}


def annotate(frame: Frame, obs: Observation, mount: Mounting, radius_m: float) -> np.ndarray:
    """A copy of the colour image with each detection's circle, colour and (x, y) in metres."""
    img = np.ascontiguousarray(frame.color).copy()
    for name in ("blue", "red", "green"):
        for i, ball in enumerate(getattr(obs, name)):
            centre = robot_to_camera(np.array([[ball.x, ball.y, radius_m]]), mount)
            u, v = project(frame.intrinsics, centre)[0]
            cv2.circle(img, (int(u), int(v)), int(ball.radius_px), DRAW_BGR[name], 2)
            label = f"{name} ({ball.x:.2f}, {ball.y:.2f})"
            if name == "blue" and obs.blue_hidden_behind == i:
                label += " +hidden"
            cv2.putText(img, label, (int(u + ball.radius_px + 4), int(v)),
                        cv2.FONT_HERSHEY_SIMPLEX, 0.55, (0, 0, 0), 3, cv2.LINE_AA)
            cv2.putText(img, label, (int(u + ball.radius_px + 4), int(v)),
                        cv2.FONT_HERSHEY_SIMPLEX, 0.55, DRAW_BGR[name], 1, cv2.LINE_AA)
    cv2.putText(img, f"frame {obs.frame}  t={obs.stamp:.3f}s", (10, 24),
                cv2.FONT_HERSHEY_SIMPLEX, 0.7, (255, 255, 255), 2, cv2.LINE_AA)
    return img
