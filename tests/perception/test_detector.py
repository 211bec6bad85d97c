"""Perception on real RealSense recordings made from synthetic frames with known poses,
played back through the real pyrealsense2 pipeline into the detector."""

from __future__ import annotations

import json
import math
import subprocess

import numpy as np
import pytest

from corral.perception.detector import Detector
from corral.perception.geometry import project, robot_to_camera
from corral.perception.observation import Ball, Observation
from corral.perception.realsense import CameraError, RealSenseCamera, Recording
from corral.perception.recording import write_bag, write_db3
from corral.perception.survey import survey
from tests import synthetic
from tests.command import CORRAL


@pytest.fixture(scope="session")
def recordings(settings, tmp_path_factory):
    """A .db3 (depth aligned to colour, bgr8) and a ROS 1 .bag (rgb8, depth from its own
    848×480 imager 15 mm to the left), both of the same scenes."""
    root = tmp_path_factory.mktemp("rec")
    db3, bag = root / "scenes.db3", root / "scenes.bag"
    write_db3(db3, synthetic.frames(settings, False), synthetic.spec(settings, False, "bgr8"))
    write_bag(bag, synthetic.frames(settings, True), synthetic.spec(settings, True, "rgb8"))
    return {"db3": db3, "bag": bag}


def _visible(settings, scene):
    """Truth balls wholly in the image and inside the gates (the in-line far ball excluded)."""
    cam = settings.camera
    out = []
    for k, (color, (x, y)) in enumerate(scene.truth()):
        if scene.inline and k == 1:
            continue
        c = robot_to_camera(np.array([[x, y, 0.036]]), cam.mounting)
        if c[0, 2] <= 0.1:
            continue
        u, v = project(cam.intrinsics, c)[0]
        r = cam.fx * 0.036 / c[0, 2] * 1.6 + 4
        z = c[0, 2]
        inside = r <= u < cam.width - r and r <= v < cam.height - r
        if inside and 0.25 <= z <= 5.0 and not (color == "blue" and z < 0.32):
            out.append((color, (x, y)))
    return out


def _play(path, settings, align=False, **detector):
    det = Detector(synthetic.with_detector(settings, **detector).detector, settings.camera)
    rec = Recording(path, align=align)
    try:
        frames = list(rec.frames())
        return frames, [det.detect(f) for f in frames]
    finally:
        rec.close()


@pytest.mark.parametrize("kind", ["db3", "bag"])
def test_every_frame_once_in_order_then_end_of_file(recordings, settings, kind):
    frames, _ = _play(recordings[kind], settings)
    assert [f.number for f in frames] == list(range(len(synthetic.SCENES)))
    assert [round(f.stamp * settings.camera.fps) for f in frames] == list(range(len(frames)))
    assert frames[0].color.shape == (720, 1280, 3)


def test_stream_layout_comes_from_the_file(recordings, settings):
    frames, _ = _play(recordings["bag"], settings)
    f = frames[0]
    assert f.depth.shape == (480, 848) and f.depth_intrinsics == synthetic.DEPTH_IMAGER
    assert f.depth_from_color[:3, 3] == pytest.approx([0.015, 0.0, 0.0], abs=1e-6)
    aligned, _ = _play(recordings["db3"], settings)
    assert aligned[0].depth.shape == (720, 1280)


@pytest.mark.parametrize("kind", ["db3", "bag"])
def test_positions_within_3cm_to_2m_and_6cm_to_4m(recordings, settings, kind):
    _, observations = _play(recordings[kind], settings)
    checked = 0
    for scene, obs in zip(synthetic.SCENES, observations, strict=True):
        truth = _visible(settings, scene)
        for color, xy in truth:
            dist = math.hypot(*xy)
            if dist > 4.0:
                continue
            found = getattr(obs, color)
            assert found, f"{color} ball at {xy} not detected"
            err = min(math.dist(b.xy, xy) for b in found)
            assert err <= (0.03 if dist <= 2.0 else 0.06), (color, xy, err)
            checked += 1
        # nothing is seen that is not there
        for color in ("blue", "red", "green"):
            for b in getattr(obs, color):
                assert any(c == color and math.dist(b.xy, xy) < 0.1
                           for c, xy in scene.truth()), (color, b)
    assert checked >= 15


@pytest.mark.parametrize("kind", ["db3", "bag"])
def test_no_detection_on_a_frame_without_balls(recordings, settings, kind):
    _, observations = _play(recordings[kind], settings)
    for scene, obs in zip(synthetic.SCENES, observations, strict=True):
        if not scene.balls:
            assert obs.counts() == (0, 0, 0)


@pytest.mark.parametrize("kind", ["db3", "bag"])
def test_hidden_ball_flag_for_two_blue_balls_in_line(recordings, settings, kind):
    _, observations = _play(recordings[kind], settings)
    for scene, obs in zip(synthetic.SCENES, observations, strict=True):
        if scene.inline:
            assert obs.blue_hidden_behind is not None
            front = obs.blue[obs.blue_hidden_behind]
            assert math.dist(front.xy, scene.truth()[0][1]) < 0.03
        else:
            assert obs.blue_hidden_behind is None


def test_fast_path_matches_full_align_within_1cm(recordings, settings):
    _, fast = _play(recordings["bag"], settings)
    _, full = _play(recordings["bag"], settings, align=True, downscale=1)
    for a, b in zip(fast, full, strict=True):
        assert a.counts() == b.counts()
        for color in ("blue", "red", "green"):
            for x, y in zip(getattr(a, color), getattr(b, color), strict=True):
                assert math.dist(x.xy, y.xy) <= 0.01


def test_gates_drop_near_blue_and_far_balls(settings):
    color_r, _ = synthetic.renderers(settings)
    rng = np.random.default_rng(0)
    pose = (0.45, 0.0, 0.0)
    balls = (synthetic.B("blue", 1.3, 0.0), synthetic.B("red", 2.2, 0.5))
    bgr, depth = color_r.render(pose, balls, rng)
    from corral.perception.frame import Frame
    frame = Frame(bgr, depth, settings.camera.intrinsics, 0.001, 0.0, 0)
    seen = Detector(settings.detector, settings.camera).detect(frame)
    assert len(seen.blue) == 1 and len(seen.red) == 1
    strict = synthetic.with_detector(settings, blue_min_range_m=1.0, max_range_m=1.2)
    gated = Detector(strict.detector, settings.camera).detect(frame)
    assert gated.blue == () and gated.red == ()


@pytest.mark.parametrize("radius_px", [60, 7])
def test_false_blob_without_matching_depth_is_dropped(settings, radius_px):
    """A blue patch on the floor 2 m ahead: far too large, or too small, for a ball there."""
    import cv2

    from corral.perception.frame import Frame
    color_r, _ = synthetic.renderers(settings)
    bgr, depth = color_r.render((0.45, 0.0, 0.0), (), np.random.default_rng(0))
    bgr = bgr.copy()
    cv2.circle(bgr, (640, 200), radius_px, (230, 80, 20), -1)
    det = Detector(settings.detector, settings.camera)
    frame = Frame(bgr, depth, settings.camera.intrinsics, 0.001, 0.0, 0)
    assert det.blobs(bgr)["blue"], "the patch is a blue blob"
    assert det.detect(frame).blue == ()


@pytest.mark.parametrize("damage", ["missing", "empty", "garbage", "truncated", "extension"])
def test_bad_recordings_give_one_line(recordings, tmp_path, damage):
    path = tmp_path / "bad.bag"
    if damage == "empty":
        path.write_bytes(b"")
    elif damage == "garbage":
        path.write_bytes(b"#ROSBAG V2.0\n" + bytes(range(256)) * 64)
    elif damage == "truncated":
        data = recordings["bag"].read_bytes()
        path.write_bytes(data[: len(data) // 3])
    elif damage == "extension":
        path = tmp_path / "frames.mp4"
        path.write_bytes(b"x")
    with pytest.raises(CameraError) as info:
        rec = Recording(path)
        list(rec.frames())
    msg = str(info.value)
    assert str(path) in msg and "\n" not in msg


def test_a_file_that_hangs_the_sdk_cannot_hang_us(recordings):
    # the child that opens it is killed after the timeout, whatever the SDK does
    with pytest.raises(CameraError, match="did not open it within"):
        Recording(recordings["db3"], open_timeout_s=0.001)


def test_missing_camera_is_one_line_error(settings):
    with pytest.raises(CameraError, match="no RealSense camera connected"):
        RealSenseCamera(settings.camera)


def test_perceive_json_lines(recordings):
    proc = subprocess.run([*CORRAL, "perceive", "--bag",
                           str(recordings["db3"]), "--json"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    lines = [json.loads(line) for line in proc.stdout.splitlines()]
    assert [d["frame"] for d in lines] == list(range(len(synthetic.SCENES)))
    assert set(lines[1]) == {"frame", "stamp", "blue", "red", "green"}
    assert len(lines[1]["blue"]) == 3 and all(len(p) == 2 for p in lines[1]["blue"])
    assert lines[0]["blue"] == lines[0]["red"] == lines[0]["green"] == []


def test_perceive_table_and_annotated_images(recordings, tmp_path):
    proc = subprocess.run([*CORRAL, "perceive", "--bag",
                           str(recordings["bag"]), "--out", str(tmp_path / "ann")],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "a blue ball hides another" in proc.stdout
    assert len(list((tmp_path / "ann").glob("frame_*.png"))) == len(synthetic.SCENES)


def _obs(blue, red=(), hidden=None, stamp=0.0):
    def balls(pts):
        return tuple(Ball(x, y, math.hypot(x, y), 10.0) for x, y in pts)
    return Observation(stamp=stamp, blue=balls(blue), red=balls(red), blue_hidden_behind=hidden)


def test_survey_averages_consistent_frames_only(settings):
    s = settings.survey
    good = [_obs([(2.0 + 0.01 * k, 0.5)], [(3.0, -0.2 - 0.01 * k)], stamp=k) for k in range(5)]
    odd = _obs([(2.0, 0.5), (1.0, 1.0)], [(3.0, -0.2)], stamp=9)  # counts disagree
    result = survey([good[0], odd, *good[1:]], s)
    assert result is not None and result.counts() == (1, 1, 0)
    assert result.blue[0].x == pytest.approx(2.02)
    assert result.red[0].y == pytest.approx(-0.22)
    assert survey(good[:4], s) is None  # not yet enough consistent frames


def test_survey_refuses_balls_that_jump(settings):
    jumpy = [_obs([(2.0 + 0.5 * (k % 2), 0.5)], stamp=k) for k in range(5)]
    assert survey(jumpy, settings.survey) is None


def test_a_blob_that_is_not_on_the_floor_is_not_a_ball(settings):
    """A blue ball of a ball's size, round in depth, but 0.2 m above the floor (a toy on a
    shelf, something over the wall): only the floor-plane check drops it."""
    from corral.perception.frame import Frame
    from corral.sim.render import SceneBall
    cam = settings.camera
    color_r, _ = synthetic.renderers(settings)
    bgr, depth = color_r.render((0.45, 0.0, 0.0), (SceneBall(2.95, 0.1, "blue", 0.236, 0.036),),
                                np.random.default_rng(0))
    frame = Frame(bgr, depth, cam.intrinsics, cam.depth_scale_m, 0.0, 0)
    loose = synthetic.with_detector(settings, floor_tolerance_m=10.0)
    assert len(Detector(loose.detector, cam).detect(frame).blue) == 1  # a ball by size
    assert Detector(settings.detector, cam).detect(frame).blue == ()
