"""run.mcap and the live view: a written file read back with the mcap reader, channel by
channel against the run; the live channels received over Foxglove's WebSocket protocol."""

from __future__ import annotations

import dataclasses
import json
import socket
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from websockets.sync.client import connect

from corral.perception.frame import Frame
from corral.sim.scenario import generate
from corral.trees.logs.runlog import ArenaBall, RunLog, TickView
from corral.trees.run.simulate import simulate
from tests.command import CORRAL
from tests.files import ROOT

SCHEMAS = {"/camera/image": "foxglove.CompressedImage",
           "/camera/calibration": "foxglove.CameraCalibration",
           "/camera/detections": "foxglove.ImageAnnotations",
           "/detections": "foxglove.SceneUpdate", "/arena": "foxglove.SceneUpdate",
           "/tf": "foxglove.FrameTransforms", "/pose/believed": "foxglove.PoseInFrame",
           "/pose/true": "foxglove.PoseInFrame", "/pose/uncertainty": "foxglove.SceneUpdate",
           "/balls/model": "foxglove.SceneUpdate", "/tree": "corral.Tree",
           "/command": "corral.Command", "/health": "corral.Health",
           "/camera/floor": "corral.Floor", "/mission": "corral.Mission",
           "/tick": "corral.Tick", "/run": "corral.Run"}


def _read(path: Path) -> tuple[dict[str, str], Counter, list[dict]]:
    """Schema name per topic, message count per topic, and the decoded /tree messages."""
    schemas, counts, tree = {}, Counter(), []
    with path.open("rb") as f:
        for schema, channel, message in make_reader(f).iter_messages():
            schemas[channel.topic] = schema.name if schema is not None else ""
            counts[channel.topic] += 1
            if channel.topic == "/tree":
                tree.append(json.loads(message.data))
    return schemas, counts, tree


@pytest.fixture(scope="module")
def rendered_run(tmp_path_factory):
    """One rendered mission of a tuning arena, with its run.mcap."""
    from corral.trees.settings import load_settings
    st = load_settings()
    out = tmp_path_factory.mktemp("run")
    result = simulate(st, generate(1), out)
    return result, out


def test_run_mcap_holds_every_channel_with_its_schema_and_count(rendered_run):
    result, out = rendered_run
    schemas, counts, tree = _read(out / "run.mcap")
    assert schemas == SCHEMAS  # no depth channel: off by default
    ticks = result.runner.ticks
    for topic in ("/tree", "/command", "/health", "/tf", "/detections", "/arena",
                  "/camera/detections", "/pose/true", "/mission", "/tick", "/balls/model"):
        assert counts[topic] == ticks, topic
    assert counts["/run"] == 1
    assert counts["/pose/believed"] == counts["/pose/uncertainty"] == ticks  # from the first
    frames = result.robot.camera.delivered  # the frames that reached the controller
    assert counts["/camera/image"] == counts["/camera/calibration"] == frames > 0
    assert counts["/camera/floor"] >= 0.9 * ticks  # every tick once a frame came
    assert tree[-1]["statuses"]["Mission"] in {"SUCCESS", "FAILURE", "RUNNING"}
    assert any("TrackBlue 1" in t["running"] for t in tree)


def test_a_moment_of_the_file_makes_a_picture(rendered_run, tmp_path):
    """The snapshot tool reads the file back: the tree path of that moment, a camera image,
    and the picture itself."""
    from corral.trees.logs.snapshot import moment, picture
    _, out = rendered_run
    m = moment(out / "run.mcap", 6.0)
    assert m["/tree"]["running"][0] == "Mission" and m["/camera/image"].format == "jpeg"
    img = picture(out / "run.mcap", 6.0)
    assert img.shape[0] > 300 and img.shape[1] > 1000
    magenta = np.all(np.abs(img.astype(int) - (200, 40, 200)) < 30, axis=2).sum()
    assert magenta > 20, "the believed robot is drawn"


def test_image_rate_and_depth_follow_the_settings(settings, tmp_path):
    """Every third frame and the depth image: the counts say so."""
    log_settings = dataclasses.replace(settings.log, image_every=3, depth=True)
    log = RunLog(log_settings, settings.camera, (5.0, 3.0), tmp_path / "run.mcap")
    c = settings.camera
    for k in range(7):
        log.frame(k / 30, Frame(np.zeros((c.height, c.width, 3), np.uint8),
                                np.full((c.height, c.width), 1000, np.uint16), c.intrinsics,
                                c.depth_scale_m, k / 30, k))
    log.close()
    schemas, counts, _ = _read(tmp_path / "run.mcap")
    assert counts["/camera/image"] == counts["/camera/depth"] == 3  # frames 0, 3 and 6
    assert schemas["/camera/depth"] == "foxglove.RawImage"


def test_live_view_serves_the_channels_over_foxglove_websocket(settings):
    log = RunLog(dataclasses.replace(settings.log, live_port=0), settings.camera, (5.0, 3.0),
                 live=True)
    try:
        with connect(f"ws://127.0.0.1:{log.port}", subprotocols=["foxglove.sdk.v1"]) as ws:
            assert ws.subprotocol == "foxglove.sdk.v1"
            channels: dict[str, int] = {}
            while "/command" not in channels:
                msg = json.loads(ws.recv(timeout=5))
                if msg["op"] == "advertise":
                    channels.update({c["topic"]: c["id"] for c in msg["channels"]})
            assert set(SCHEMAS) - {"/camera/image", "/camera/calibration"} <= set(channels)
            ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                {"id": 7, "channelId": channels["/command"]}]}))
            view = TickView(now=1.0, observation=None, pose=(1.0, 0.0, 0.0),
                            command=(0.5, 0.0, 0.0, 0.0, 0.0), filtered_by=(),
                            running=("Mission",), doing="", statuses={"Mission": "RUNNING"},
                            link_healthy=True, balls=(ArenaBall("green", 0.05, 0.3),))
            received = None
            for _ in range(200):  # the subscription lands asynchronously: log until it does
                log.tick(view)
                try:
                    received = ws.recv(timeout=0.05)
                except TimeoutError:
                    continue
                if isinstance(received, bytes):
                    break
            assert isinstance(received, bytes) and received[0] == 1  # a message-data frame
            assert int.from_bytes(received[1:5], "little") == 7  # on our subscription
            assert json.loads(received[13:])["forward"] == 0.5
    finally:
        log.close()


def test_the_layout_in_docs_is_the_one_the_code_makes_and_names_logged_topics():
    from corral.trees.logs.runlog import TOPICS, foxglove_layout
    docs = ROOT / "docs" / "foxglove-layout.json"
    layout = json.loads(docs.read_text())
    assert layout == json.loads(foxglove_layout())
    text = json.dumps(layout)
    named = {t for t in TOPICS if f'"{t}' in text}
    assert {"/camera/image", "/camera/detections", "/tree"} <= named
    assert '"/command.forward"' in text


def test_corral_sim_live_serves_the_run_to_a_websocket_client(tmp_path):
    """`corral sim --live --real-time`: the run's channels arrive as it happens."""
    import subprocess
    overlay = tmp_path / "port.yaml"
    overlay.write_text("log:\n  live_port: 0\n")  # any free port; the CLI prints it
    proc = subprocess.Popen([*CORRAL, "sim", "--seed", "1",
                             "--perception", "model", "--live", "--real-time", "--config",
                             str(overlay), "--out", str(tmp_path / "run")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert line.startswith("live view: ws://127.0.0.1:"), line
        url = line.split()[2]
        with connect(url, subprotocols=["foxglove.sdk.v1"]) as ws:
            channels: dict[str, int] = {}
            while "/tree" not in channels:
                msg = json.loads(ws.recv(timeout=10))
                if msg["op"] == "advertise":
                    channels.update({c["topic"]: c["id"] for c in msg["channels"]})
            ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                {"id": 3, "channelId": channels["/tree"]}]}))
            while isinstance(data := ws.recv(timeout=10), str):
                pass  # more advertisements until the first message of the run
            assert json.loads(data[13:])["running"][0] == "Mission"
    finally:
        proc.terminate()
        proc.communicate(timeout=30)


def test_a_live_port_in_use_is_one_line(tmp_path):
    import subprocess
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen(1)
        port = taken.getsockname()[1]
        overlay = tmp_path / "port.yaml"
        overlay.write_text(f"log:\n  live_port: {port}\n")
        proc = subprocess.run([*CORRAL, "sim", "--perception",
                               "model", "--live", "--config", str(overlay), "--out",
                               str(tmp_path / "run")], capture_output=True, text=True,
                              timeout=120)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
    assert f"127.0.0.1:{port}" in proc.stderr and "log.live_port" in proc.stderr


def test_on_the_robot_an_image_without_room_is_dropped_not_waited_for(settings):
    """never_wait: the tick loop never blocks on the encoder; what did not fit is counted."""
    log = RunLog(settings.log, settings.camera, (5.0, 3.0), never_wait=True)
    c = settings.camera
    frame = Frame(np.zeros((c.height, c.width, 3), np.uint8), np.zeros((c.height, c.width),
                  np.uint16), c.intrinsics, c.depth_scale_m, 0.0, 0)
    log.jobs.put(None)  # the encoder stops taking images: the queue fills and stays full
    log.encoder.join()
    for k in range(log.jobs.maxsize + 5):
        log.frame(k / 30, frame)
    assert log.images_dropped == 5
    while not log.jobs.empty():
        log.jobs.get_nowait()
    log.close()
