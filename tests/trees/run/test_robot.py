"""The robot side: the fixed-rate tick loop with the camera on its own thread, the command
filters after the tree, and ``corral run --camera`` against a real TCP listener."""

from __future__ import annotations

import dataclasses
import io
import json
import queue
import re
import socket
import struct
import subprocess
import threading
from collections import Counter

import pytest
from mcap.reader import make_reader

from corral.behaviours import blackboard as K
from corral.perception.feed import FrameFeed
from corral.perception.frame import Frame
from corral.perception.geometry import Pose2
from corral.perception.realsense import CameraError
from corral.perception.recording import write_db3
from corral.transport.client import MyRioClient
from corral.transport.codec import FRAME_BYTES, FRAME_VALUES, STOP
from corral.trees.run.robot import RobotLoop
from tests import synthetic
from tests.command import CORRAL
from tests.conftest import link_to
from tests.mission_harness import Script

START_VIEW = 1  # synthetic.SCENES[1]: the start, three blue and two red balls ahead


@pytest.fixture(scope="module")
def start_frame(settings) -> Frame:
    bgr, depth = list(synthetic.frames(settings, False))[START_VIEW]
    return Frame(bgr, depth, settings.camera.intrinsics, settings.camera.depth_scale_m, 0.0, 0)


@pytest.fixture(scope="module")
def start_recording(settings, tmp_path_factory):
    """Two seconds of the start view, as the SDK's own recorder writes them."""
    path = tmp_path_factory.mktemp("run") / "start.db3"
    bgr_depth = list(synthetic.frames(settings, False))[START_VIEW]
    write_db3(path, (bgr_depth for _ in range(60)), synthetic.spec(settings, False, "bgr8"))
    return path


class Camera:
    """The test's camera: frames it is handed go to the feed's thread; it can stall, or fail
    as an unplugged camera does."""

    def __init__(self) -> None:
        self.q: queue.Queue = queue.Queue()

    def frames(self):
        while (item := self.q.get()) is not None:
            if isinstance(item, Exception):
                raise item
            yield item


class Clock:
    """Simulated wall clock for the loop: sleeping moves it; frames are handed over on
    schedule, and each is waited for until the feed's thread has it (no timing involved)."""

    def __init__(self, camera: Camera, frame: Frame, fps: float = 30.0) -> None:
        self.now, self.camera, self.frame, self.period = 0.0, camera, frame, 1 / fps
        self.next_frame, self.number = 0.0, 0
        self.stalled: list[tuple[float, float]] = []
        self.feed: FrameFeed | None = None

    def __call__(self) -> float:
        return self.now

    def sleep(self, dt: float) -> None:
        end = self.now + dt
        while self.next_frame <= end:
            self.now = self.next_frame
            if not any(a <= self.now < b for a, b in self.stalled):
                before = self.feed.received
                self.camera.q.put(dataclasses.replace(self.frame, number=self.number))
                self.number += 1
                while self.feed.received == before and self.feed.error is None:
                    threading.Event().wait(0.001)  # hand-over to the feed's thread
            self.next_frame += self.period
        self.now = end


def _loop(settings, start_frame, listener, **run):
    camera = Camera()
    clock = Clock(camera, start_frame)
    feed = FrameFeed(camera.frames(), clock).start()
    clock.feed = feed
    st = dataclasses.replace(settings, run=dataclasses.replace(settings.run, **run))
    client = MyRioClient(link_to(settings, listener.getsockname()[1])).start()
    assert client.wait_connected(10)
    log = io.StringIO()
    loop = RobotLoop(st, feed, client, clock=clock, sleep=clock.sleep, log_file=log)
    return loop, camera, clock, client, log


def _ticks(log: io.StringIO) -> list[dict]:
    return [json.loads(line) for line in log.getvalue().splitlines()]


def test_a_stalled_camera_stops_the_robot_every_tick_then_the_mission_resumes(
        settings, start_frame, listener):
    loop, camera, clock, client, log = _loop(settings, start_frame, listener)
    clock.stalled = [(3.0, 4.0)]  # no frame for one second, mid-mission
    loop.run(max_ticks=int(5.0 * settings.run.tick_hz))
    client.close()
    ticks = _ticks(log)
    moving = [t for t in ticks if t["t"] < 3.0 and t["command"] != [0.0] * 5]
    assert moving, "the mission was driving before the stall"
    age = settings.behaviours.safety.max_observation_age_s
    last_frame = 3.0  # the last frame came at the latest then
    during = [t for t in ticks if last_frame + age + 1e-6 < t["t"] < 4.0]
    # the loop kept ticking at its own rate, and every one of those ticks sent STOP
    assert len(during) >= (4.0 - last_frame - age) * settings.run.tick_hz - 2
    assert all(t["command"] == [0.0] * 5 for t in during)
    assert all(t["running"][-1] == "Stop" for t in during)
    after = [t for t in ticks if t["t"] >= 4.0]
    assert any(t["command"] != [0.0] * 5 for t in after), "the mission resumed"
    assert loop.runner.watch.get(K.PLAN) is not None
    camera.q.put(None)


def test_an_unplugged_camera_is_one_line_after_stop(settings, start_frame, listener):
    loop, camera, clock, client, log = _loop(settings, start_frame, listener)
    sent = []
    loop.runner.send = lambda cmd: sent.append(cmd)  # what the wheels get, in order
    clock.stalled = [(2.0, 1e9)]
    loop.run(max_ticks=int(1.9 * settings.run.tick_hz))
    camera.q.put(CameraError("RealSense camera 'D435' was disconnected"))
    with pytest.raises(CameraError) as info:
        loop.run()
    client.close()
    assert "disconnected; the robot was stopped" in str(info.value)
    assert "\n" not in str(info.value)
    assert sent[-1] == STOP


def test_a_recording_that_ends_stops_the_robot(settings, start_frame, listener):
    loop, camera, clock, client, log = _loop(settings, start_frame, listener)
    loop.run(max_ticks=40)
    camera.q.put(None)  # end of file
    while loop.feed.error is None and not loop.feed._done.is_set():
        threading.Event().wait(0.001)
    sent = []
    loop.runner.send = lambda cmd: sent.append(cmd)
    outcome = loop.run()
    client.close()
    # at most the last frame's tick, then STOP
    assert outcome.reason == "the camera's recording ended" and sent[-1] == STOP
    assert len(sent) <= 2


def _pose_writer():
    """The test's own blackboard client for ``/mission/pose`` (the seam these tests set)."""
    import py_trees
    board = py_trees.blackboard.Client(name="test")
    board.register_key(key=K.POSE, access=py_trees.common.Access.WRITE)
    return board


def test_guard_stop_reaches_the_wheels_unchanged_next_to_a_wall(settings):
    """The guard's Stop must not be rewritten by the wall filter into a push-off."""
    script = Script(settings)
    script.tick(settings.survey.frames + settings.confirm.frames + 3)
    a = settings.behaviours.arena
    board = _pose_writer()
    near = Pose2(2.5, a.width_m / 2 - a.body_width_m / 2 - 0.02, 0.0)  # inside the wall margin
    script.stale = True
    for _ in range(5):
        board.set(K.POSE, near)
        script.tick()
    assert script.sent[-5:] == [STOP] * 5


def test_the_wall_filter_acts_on_motion_after_the_tree(settings):
    script = Script(settings)
    a = settings.behaviours.arena
    cmd = dataclasses.replace(STOP, left=0.5)
    _pose_writer().set(K.POSE, Pose2(2.5, a.width_m / 2 - a.body_width_m / 2 - 0.02, 0.0))
    out, by = script.runner.filtered(cmd)
    assert by == ["Keep off the walls"] and out.left == pytest.approx(-a.push_off)
    assert script.runner.filtered(STOP) == (STOP, [])


def _frames_from(conn: socket.socket) -> list[tuple[float, ...]]:
    data = bytearray()
    while chunk := conn.recv(65536):
        data += chunk
    assert len(data) % FRAME_BYTES == 0, "whole 96-byte frames only"
    return [struct.unpack(f"<{FRAME_VALUES}f", bytes(data[i:i + FRAME_BYTES]))
            for i in range(0, len(data), FRAME_BYTES)]


def test_corral_run_replays_a_recording_as_the_camera_to_a_tcp_peer(
        settings, start_recording, listener, tmp_path):
    port = listener.getsockname()[1]
    proc = subprocess.Popen([*CORRAL, "run", "--camera",
                             str(start_recording), "--myrio", f"127.0.0.1:{port}",
                             "--log", str(tmp_path / "ticks.jsonl")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    conn, _ = listener.accept()
    conn.settimeout(60)
    frames = _frames_from(conn)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 0, err
    assert "the camera's recording ended" in out and "the robot was stopped" in out
    fmap = settings.myrio.frame
    mapped = {index for index, _ in fmap.slots()}
    assert len(frames) > 40
    for values in frames:
        assert all(v == 0.0 for i, v in enumerate(values) if i not in mapped)
        assert all(-1.0 <= v <= 1.0 for v in values)
    assert frames[0] == (0.0,) * FRAME_VALUES and frames[-1] == (0.0,) * FRAME_VALUES
    moving = [v for v in frames if any(v)]
    assert moving, "the mission commanded motion from the recording's view"
    # run.mcap beside the log: a tick per JSON line, an image per frame the loop took
    ticks = len((tmp_path / "ticks.jsonl").read_text().splitlines())
    taken = int(re.search(r"after \d+ ticks \((\d+) frames", out).group(1))
    counts: Counter = Counter()
    with (tmp_path / "run.mcap").open("rb") as f:
        for _, channel, _ in make_reader(f).iter_messages():
            counts[channel.topic] += 1
    assert counts["/tree"] == counts["/command"] == ticks > 0
    assert counts["/camera/image"] >= taken > 0  # frames that failed detection are logged too
    # the robot's log replays to the bit: its wall clock and late frames are in the records
    done = subprocess.run([*CORRAL, "replay", str(tmp_path / "run.mcap")], capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"robot run of the robot, {ticks} ticks logged" in done.stdout
    assert f"{ticks} of {ticks} commands the same to the bit" in done.stdout


@pytest.mark.parametrize("value", ["nohost", "host:", ":4000", "h:99999", "h:port"])
def test_run_myrio_address_errors_are_one_line(value):
    proc = subprocess.run([*CORRAL, "run", "--myrio", value],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
    assert "--myrio: expected HOST:PORT" in proc.stderr and repr(value) in proc.stderr


def test_run_with_a_bad_recording_is_one_line(tmp_path):
    bad = tmp_path / "x.bag"
    bad.write_bytes(b"not a bag")
    proc = subprocess.run([*CORRAL, "run", "--camera", str(bad)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and str(bad) in proc.stderr


def test_run_loop_without_a_recording_is_one_line():
    proc = subprocess.run([*CORRAL, "run", "--loop"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
    assert "--loop: goes with --camera" in proc.stderr
