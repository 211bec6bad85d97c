"""Draw the floor the detector fits over a rendered frame (the README's docs/floor-fit.png).

python scripts/floor_picture.py docs/floor-fit.png
"""

from __future__ import annotations

import sys
from pathlib import Path

import cv2
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from corral.perception.floor import configured, fit_plane, frame_points, sample_grid  # noqa: E402
from corral.perception.frame import Frame  # noqa: E402
from corral.perception.geometry import project, robot_to_camera  # noqa: E402
from corral.trees.settings import load_settings  # noqa: E402
from tests.synthetic import SCENES, frames, off_mounting  # noqa: E402


def main(out: str) -> None:
    """Draws docs/floor-fit.png: the floor fitted over a rendered frame, off its mounting."""
    settings = load_settings()
    cam, fs = settings.camera, settings.detector.floor
    truth = off_mounting(settings, 2.5, 1.5, 0.015)
    bgr, depth = list(frames(settings, False, mount=truth, scenes=SCENES[1:2]))[0]
    frame = Frame(bgr, depth, cam.intrinsics, cam.depth_scale_m, 0.0, 0)
    prior = configured(cam.mounting)
    fit = fit_plane(frame_points(frame, fs), prior, fs, np.random.default_rng(0))
    assert fit is not None
    normal, height, _ = fit
    img = bgr.copy()
    u, v = sample_grid(cam.width, cam.height, fs)
    z = depth[v, u] * cam.depth_scale_m
    rays = np.stack([(u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, np.ones(len(u))], 1)
    on = np.abs((rays * z[:, None]) @ normal + height) <= fs.inlier_m
    for ui, vi, ok in zip(u, v, on, strict=True):
        cv2.circle(img, (int(ui), int(vi)), 6, (60, 200, 60) if ok else (40, 40, 230), -1)
    from corral.perception.geometry import mounting_from_floor
    pitch, roll = mounting_from_floor(normal)
    fitted = configured(cam.mounting).mounting(cam.mounting)
    fitted = type(fitted)(fitted.forward_m, fitted.left_m, height, pitch, roll)
    for x in (1.0, 2.0, 3.0, 4.0):
        pts = robot_to_camera(np.array([[x, y, 0.0] for y in np.linspace(-1.5, 1.5, 40)]),
                              fitted)
        pix = project(cam.intrinsics, pts[pts[:, 2] > 0.1]).astype(np.int32)
        cv2.polylines(img, [pix], False, (0, 230, 255), 2, cv2.LINE_AA)
        cv2.putText(img, f"{x:.0f} m", tuple(int(c) for c in pix[len(pix) // 2] + (0, -8)),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.8, (0, 230, 255), 2, cv2.LINE_AA)
    text = (f"fitted: pitch {np.degrees(pitch):.2f} deg, roll {np.degrees(roll):.2f} deg, "
            f"height {height:.3f} m   (configured 18.00, 0.00, 0.300; true "
            f"{np.degrees(truth.pitch_rad):.2f}, {np.degrees(truth.roll_rad):.2f}, "
            f"{truth.height_m:.3f})")
    cv2.rectangle(img, (0, 0), (cam.width, 44), (0, 0, 0), -1)
    cv2.putText(img, text, (12, 30), cv2.FONT_HERSHEY_SIMPLEX, 0.75, (255, 255, 255), 2,
                cv2.LINE_AA)
    cv2.imwrite(out, cv2.resize(img, (cam.width * 3 // 4, cam.height * 3 // 4),
                                interpolation=cv2.INTER_AREA))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "docs/floor-fit.png")
