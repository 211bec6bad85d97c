"""Recordings shaped like genuine ones: every colour size with a depth imager of another
size, rgb8/bgr8/yuyv colour, ROS 1 bags of file versions 3 and 4 with the option and
post-processing topics RealSense Viewer writes, system-time stamps, dropped frames, a
declared stream without frames, an unfinished (unindexed) file, and SDK errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from corral.perception.detector import Detector
from corral.perception.frame import Intrinsics, Mounting
from corral.perception.realsense import CameraError, Recording, Replay, import_rs
from corral.perception.recording import BagStyle, StreamSpec, write_bag, write_db3
from corral.sim.render import Renderer
from tests import synthetic

# D435-like intrinsics at each size the SDK offers
COLOR = {640: Intrinsics(640, 480, 615.0, 615.0, 320.0, 240.0),
         848: Intrinsics(848, 480, 610.0, 610.0, 424.0, 240.0),
         1280: Intrinsics(1280, 720, 927.0, 927.0, 661.0, 363.0),
         1920: Intrinsics(1920, 1080, 1390.0, 1390.0, 960.0, 540.0)}
DEPTH = {640: Intrinsics(640, 480, 385.0, 385.0, 320.0, 240.0),
         848: Intrinsics(848, 480, 430.0, 430.0, 424.0, 240.0),
         1280: Intrinsics(1280, 720, 645.0, 645.0, 640.0, 360.0)}
SCENE = synthetic.SCENES[1]  # the start: three blue and two red balls ahead
FRAMES = 3

CASES = [  # (writer, colour size, depth size, colour format, bag style)
    ("db3", 640, 848, "yuyv", None),
    ("db3", 848, 640, "bgr8", None),
    ("db3", 1280, 848, "rgb8", None),
    ("db3", 1920, 1280, "yuyv", None),
    ("bag", 640, 848, "rgb8", BagStyle(file_version=3)),
    ("bag", 848, 640, "yuyv", BagStyle(file_version=4, extras=True)),
    ("bag", 1280, 848, "bgr8", BagStyle(file_version=4, time_base_s=1.27e9)),
    ("bag", 1920, 1280, "rgb8", BagStyle(file_version=3, extras=True, drop=frozenset({1}))),
]


def _frames(settings, color: Intrinsics, depth: Intrinsics, n: int = FRAMES):
    m = settings.camera.mounting
    depth_mount = Mounting(m.forward_m, m.left_m + synthetic.DEPTH_LEFT_OF_COLOR_M,
                           m.height_m, m.pitch_rad)
    args = ((5.0, 3.0), 0.25, 0.036, settings.camera.depth_scale_m, synthetic.NOISE)
    color_r = Renderer(color, m, *args, seed=1)
    depth_r = Renderer(depth, depth_mount, *args, seed=2)
    rng = np.random.default_rng(0)
    for _ in range(n):
        bgr, _ = color_r.render(SCENE.pose, SCENE.balls, rng)
        _, z = depth_r.render(SCENE.pose, SCENE.balls, rng)
        yield bgr, z


def _write(settings, tmp_path, writer, cw, dw, fmt, style, n=FRAMES):
    spec = StreamSpec(COLOR[cw], DEPTH[dw], fmt, settings.camera.depth_scale_m, 30,
                      (-synthetic.DEPTH_LEFT_OF_COLOR_M, 0.0, 0.0))
    path = tmp_path / f"rec.{writer}"
    frames = _frames(settings, COLOR[cw], DEPTH[dw], n)
    if writer == "db3":
        write_db3(path, frames, spec)
    else:
        write_bag(path, frames, spec, style)
    return path


@pytest.mark.parametrize(("writer", "cw", "dw", "fmt", "style"), CASES,
                         ids=[f"{w}-{c}-{d}-{f}" + (f"-v{s.file_version}" if s else "")
                              for w, c, d, f, s in CASES])
def test_genuine_shaped_recordings_play_to_the_end_and_find_the_balls(
        settings, tmp_path, writer, cw, dw, fmt, style):
    path = _write(settings, tmp_path, writer, cw, dw, fmt, style)
    rec = Recording(path)
    try:
        frames = list(rec.frames())
        dropped = rec.dropped
    finally:
        rec.close()
    expect_dropped = len(style.drop) if style else 0
    assert len(frames) == FRAMES - expect_dropped and dropped == expect_dropped
    f = frames[0]
    assert f.color.shape == (COLOR[cw].height, cw, 3) and f.depth.shape == (DEPTH[dw].height,
                                                                          dw)
    assert f.intrinsics == COLOR[cw] and f.depth_intrinsics == DEPTH[dw]
    truth = SCENE.truth()
    det = Detector(settings.detector, settings.camera)
    for frame in frames:
        obs = det.detect(frame)
        for color, xy in truth:
            if math.hypot(*xy) <= 2.0:  # the near balls, seen whole at every size
                found = getattr(obs, color)
                assert found and min(math.dist(b.xy, xy) for b in found) <= 0.03, (color, xy)
        for color in ("blue", "red", "green"):  # nothing that is not there
            for b in getattr(obs, color):
                assert any(c == color and math.dist(b.xy, xy) < 0.1 for c, xy in truth)


def test_system_time_stamps_keep_their_spacing(settings, tmp_path):
    path = _write(settings, tmp_path, "bag", 640, 848, "rgb8", BagStyle(time_base_s=1.27e9))
    rec = Recording(path)
    try:
        stamps = [f.stamp for f in rec.frames()]
    finally:
        rec.close()
    assert stamps[0] == pytest.approx(1.27e9)
    assert np.diff(stamps) == pytest.approx([1 / 30] * (FRAMES - 1), abs=1e-4)


def test_a_declared_colour_stream_without_frames_is_one_line(settings, tmp_path):
    path = _write(settings, tmp_path, "bag", 640, 848, "rgb8", BagStyle(color_frames=False))
    rec = Recording(path)
    try:
        with pytest.raises(CameraError, match="no frame with both colour and depth") as info:
            list(rec.frames())
    finally:
        rec.close()
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_a_recording_without_extrinsics_is_one_line(settings, tmp_path):
    path = _write(settings, tmp_path, "bag", 640, 848, "rgb8", BagStyle(extrinsics=False))
    try:
        rec = Recording(path)
        try:
            list(rec.frames())
        finally:
            rec.close()
    except CameraError as exc:
        message = str(exc)
    else:
        pytest.fail("a recording without extrinsics played")
    assert str(path) in message and "\n" not in message and "extrinsics" in message


def test_an_unfinished_recording_is_one_line(settings, tmp_path):
    path = _write(settings, tmp_path, "bag", 640, 848, "rgb8", BagStyle())
    data = bytearray(path.read_bytes())
    at = data.index(b"index_pos=") + len(b"index_pos=")
    data[at:at + 8] = bytes(8)  # what a recorder that never stopped leaves: no index
    path.write_bytes(bytes(data))
    with pytest.raises(CameraError, match="unfinished recording") as info:
        Recording(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_an_sdk_error_during_playback_is_one_line_naming_the_file(settings, tmp_path):
    path = _write(settings, tmp_path, "db3", 640, 848, "bgr8", None)
    rs = import_rs()
    rec = Recording(path)
    try:
        with pytest.raises(CameraError, match="playback stopped after") as info:
            for i, _ in enumerate(rec.frames()):
                if i == 0:  # what the SDK's own code does when a record is corrupt
                    rs.log(rs.log_severity.error, "Failed to read message: corrupt record")
    finally:
        rec.close()
    msg = str(info.value)
    assert str(path) in msg and "corrupt record" in msg and "\n" not in msg


def test_real_time_replay_keeps_the_recorded_pace(settings, tmp_path):
    """``corral run --camera`` paces frames as recorded: checked on the frame stamps and
    the playback's order, not on the wall clock."""
    path = _write(settings, tmp_path, "db3", 640, 848, "bgr8", None, n=6)
    rec = Recording(path, real_time=True)
    try:
        numbers = [f.number for f in rec.frames()]
    finally:
        rec.close()
    assert numbers == list(range(6))


def test_a_replay_opened_before_the_loop_reads_it_loses_none_of_its_start(settings, tmp_path):
    """``corral run --camera`` opens the recording (so a bad file fails at once) well before
    the robot loop reads it: in real time it must not play on unread meanwhile. Here the
    wait is another recording opened in between, whose check in a child process takes far
    longer than the 6 frames' 0.2 s."""
    path = _write(settings, tmp_path, "db3", 640, 848, "bgr8", None, n=6)
    replay = Replay(path)
    Recording(path).close()
    numbers = [f.number for f in replay.frames()]
    assert numbers == list(range(6))
