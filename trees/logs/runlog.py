"""A run as people look at it: ``run.mcap`` for Foxglove, and the same channels live.

One foxglove-sdk Context per run carries every channel; an MCAP writer and, with
``--live``, a Foxglove WebSocket server on 127.0.0.1 are its sinks. Frames follow
Foxglove's transform convention: ``world`` (the arena, x along it from the basket wall,
z up) → ``robot`` (the believed pose) → ``camera`` (optical: x right, y down, z
forward); in the simulator ``robot_true`` hangs off ``world`` too. Channels:

- ``/camera/image`` (CompressedImage, JPEG) every ``image_every`` frames, with
  ``/camera/calibration``; ``/camera/depth`` (RawImage, 16UC1) when ``depth`` is on;
- ``/camera/detections`` (ImageAnnotations): circles on the image where balls were seen;
- ``/detections`` (SceneUpdate, frame ``robot``): the confirmed balls;
- ``/arena`` (SceneUpdate, frame ``world``): walls and balls (simulator: the truth);
- ``/tf`` (FrameTransforms), ``/pose/believed`` and, simulated, ``/pose/true`` (PoseInFrame);
- ``/pose/uncertainty`` (SceneUpdate, frame ``world``): the believed pose's 2σ ellipse;
- ``/balls/model`` (SceneUpdate, frame ``world``): each ball on the floor as the ball model
  holds it, a 2σ ellipse in its colour;
- ``/tree`` (JSON): the running path, what the deepest behaviour does, every status;
- ``/command`` (JSON): the command sent and the filters that changed it;
- ``/health`` (JSON): link, observation age, frames;
- ``/mission`` (JSON): where each ball held was taken in, the balls missing, the ball
  model's balls (place, velocity, covariance, state), the route;
- ``/camera/floor`` (JSON): the floor fitted in depth (the camera's pitch, roll, height and
  where they came from); the ``robot`` → ``camera`` transform follows it;
- ``/tick`` (JSON, schema corral.tick/1, trees.logs.ticklog): everything the tree read each tick
  and what it did, exact, for ``corral replay`` and ``corral fit-world``;
- ``/run`` (JSON, schema corral.run/1), once at the start: the settings the run had, where
  it ran (``sim`` or ``robot``) and which channels only the simulator writes.
Images are encoded on a worker thread so the tick loop does not wait for JPEG; on the
robot (``never_wait``) an image the worker has no room for is dropped and counted.
"""

from __future__ import annotations

import json
import math
import queue
import threading
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import foxglove
import numpy as np
from foxglove import Channel, Context, Schema
from foxglove.channels import (
    CameraCalibrationChannel,
    CompressedImageChannel,
    FrameTransformsChannel,
    ImageAnnotationsChannel,
    PoseInFrameChannel,
    RawImageChannel,
    SceneUpdateChannel,
)
from foxglove.messages import (
    CameraCalibration,
    CircleAnnotation,
    Color,
    CompressedImage,
    CubePrimitive,
    CylinderPrimitive,
    FrameTransform,
    FrameTransforms,
    ImageAnnotations,
    Point2,
    Pose,
    PoseInFrame,
    Quaternion,
    RawImage,
    SceneEntity,
    SceneUpdate,
    SpherePrimitive,
    Timestamp,
    Vector3,
)

from corral.behaviours.blackboard import CLOCK, LINK_HEALTHY, OBSERVATION, POSE, POSE_COV, SENT
from corral.perception.frame import CameraSettings, Frame
from corral.perception.geometry import (
    camera_rotation,
    ellipse,
    project,
    quaternion_from_matrix,
    robot_to_camera,
)
from corral.perception.observation import COLORS, Observation
from corral.trees.runner import Runner

BALL_RGBA = {"blue": (0.1, 0.3, 1.0, 1.0), "red": (1.0, 0.15, 0.1, 1.0),
             "green": (0.1, 0.8, 0.2, 1.0)}
TOPICS = ("/camera/image", "/camera/calibration", "/camera/depth", "/camera/detections",
          "/detections", "/arena", "/tf", "/pose/believed", "/pose/true", "/pose/uncertainty",
          "/balls/model", "/tree", "/command", "/health", "/camera/floor", "/tick", "/run")


@dataclass(frozen=True)
class LogSettings:
    """What goes into run.mcap and the live view (config key ``log``)."""

    mcap: bool
    image_every: int = field(metadata={"range": (0, 1000)})
    image_scale: float = field(metadata={"range": (0.1, 1.0)})
    jpeg_quality: int = field(metadata={"range": (10, 100)})
    depth: bool
    live_port: int = field(metadata={"range": (0, 65535)})


@dataclass(frozen=True)
class ArenaBall:
    """A ball of the arena view, world frame (m); ``state`` is the simulator's."""

    color: str
    x: float
    y: float
    state: str = "floor"


@dataclass(frozen=True)
class TickView:
    """What one tick shows, gathered by the caller from the runner and the world."""

    now: float
    observation: Observation | None
    pose: tuple[float, float, float] | None
    command: Sequence[float]
    filtered_by: Sequence[str]
    running: Sequence[str]
    doing: str
    statuses: dict[str, str]
    link_healthy: bool
    balls: Sequence[ArenaBall]  # simulator: the truth; robot: the known green balls
    true_pose: tuple[float, float, float] | None = None
    pose_cov: tuple[tuple[float, ...], ...] | None = None  # the believed pose's covariance
    mission: dict[str, Any] = field(default_factory=dict)  # held, missing, the route
    record: dict[str, Any] = field(default_factory=dict)  # the tick's record (trees.logs.ticklog)


def tick_view(runner: Runner, balls: Sequence[ArenaBall],
              true_pose: Sequence[float] | None = None) -> TickView:
    """The tick the runner has just made, as the log shows it."""
    nodes = runner.running_nodes()
    pose = runner.watch.get(POSE)
    return TickView(now=float(runner.watch.get(CLOCK)), observation=runner.watch.get(OBSERVATION),
                    pose=None if pose is None else tuple(pose),
                    command=runner.watch.get(SENT).values(), filtered_by=runner.last_filtered,
                    running=[n.name for n in nodes], doing=nodes[-1].feedback_message,
                    statuses=runner.snapshot(), link_healthy=bool(runner.watch.get(LINK_HEALTHY)),
                    balls=balls, true_pose=None if true_pose is None else (
                        float(true_pose[0]), float(true_pose[1]), float(true_pose[2])),
                    pose_cov=runner.watch.get(POSE_COV),
                    mission=runner.record.get("mission") or runner.mission_state(),
                    record=runner.record)


def _stamp(now: float) -> Timestamp:
    sec = math.floor(now)
    return Timestamp(sec, min(999_999_999, round((now - sec) * 1e9)))


def _yaw(yaw: float) -> Quaternion:
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))


def _color(rgba: tuple[float, float, float, float]) -> Color:
    return Color(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])


def _json_channel(topic: str, name: str, properties: dict[str, Any],
                  context: Context) -> Channel:
    """A JSON channel with a named JSON schema, so readers can tell the channels apart."""
    schema = Schema(name=name, encoding="jsonschema", data=json.dumps(
        {"type": "object", "properties": properties}).encode())
    return Channel(topic, schema=schema, message_encoding="json", context=context)


class LiveViewError(RuntimeError):
    """The live view cannot start (its port is taken); the message is one line."""


class RunLog:
    """The channels of one run, written to a file and/or served live on 127.0.0.1.

    The channels of one run, written to ``mcap_path`` and/or served live on
    127.0.0.1:``live_port``. ``close()`` finishes the file and stops the server.
    """

    def __init__(self, settings: LogSettings, camera: CameraSettings, arena: tuple[float, float],
                 mcap_path: Path | None = None, live: bool = False,
                 ball_diameter_m: float = 0.072, never_wait: bool = False,
                 live_host: str = "127.0.0.1", run: dict[str, Any] | None = None) -> None:
        """``run``: the ``/run`` record (trees.logs.ticklog.run_record), written first."""
        self.settings, self.camera, self.live_host = settings, camera, live_host
        self.ball_d = ball_diameter_m
        self.context = Context()
        ctx = self.context
        self.writer = None if mcap_path is None else foxglove.open_mcap(
            mcap_path, allow_overwrite=True, context=ctx)
        self.server = None
        if live:
            try:
                self.server = foxglove.start_server(name="corral", host=live_host,
                                                    port=settings.live_port, context=ctx)
            except RuntimeError as exc:  # the SDK's one error type: a port in use, mostly
                if self.writer is not None:
                    self.writer.close()
                raise LiveViewError(f"--live: cannot serve on {live_host}:{settings.live_port} "
                                    f"(log.live_port): {exc}") from None
        self.image = CompressedImageChannel("/camera/image", context=ctx)
        self.calibration = CameraCalibrationChannel("/camera/calibration", context=ctx)
        self.depth = RawImageChannel("/camera/depth", context=ctx) if settings.depth else None
        self.annotations = ImageAnnotationsChannel("/camera/detections", context=ctx)
        self.detections = SceneUpdateChannel("/detections", context=ctx)
        self.scene = SceneUpdateChannel("/arena", context=ctx)
        self.tf = FrameTransformsChannel("/tf", context=ctx)
        self.believed = PoseInFrameChannel("/pose/believed", context=ctx)
        self.true = PoseInFrameChannel("/pose/true", context=ctx)
        self.uncertainty = SceneUpdateChannel("/pose/uncertainty", context=ctx)
        self.model = SceneUpdateChannel("/balls/model", context=ctx)
        self.tree = _json_channel("/tree", "corral.Tree", {
            "running": {"type": "array"}, "doing": {"type": "string"},
            "statuses": {"type": "object"}}, ctx)
        self.command = _json_channel("/command", "corral.Command", {
            **{k: {"type": "number"} for k in ("forward", "left", "turn", "roller", "lift")},
            "filtered_by": {"type": "array"}}, ctx)
        self.health = _json_channel("/health", "corral.Health", {
            "link_healthy": {"type": "boolean"}, "observation_age_s": {"type": "number"},
            "frames": {"type": "integer"}, "images_dropped": {"type": "integer"}}, ctx)
        self.mission = _json_channel("/mission", "corral.Mission", {
            "held": {"type": "array"}, "missing": {"type": "array"}, "balls": {"type": "array"},
            "route": {"type": "object"}}, ctx)
        self.floor = _json_channel("/camera/floor", "corral.Floor", {
            "pitch_deg": {"type": "number"}, "roll_deg": {"type": "number"},
            "height_m": {"type": "number"}, "source": {"type": "string"},
            "inliers": {"type": "integer"}}, ctx)
        self.ticks = _json_channel("/tick", "corral.Tick", {
            "schema": {"type": "string"}, "clock": {"type": "number"},
            "observation": {"type": ["object", "null"]}, "command": {"type": "array"},
            "transitions": {"type": "array"}}, ctx)
        self.run = _json_channel("/run", "corral.Run", {
            "schema": {"type": "string"}, "origin": {"type": "string"},
            "settings": {"type": "object"}, "sim_only": {"type": "array"}}, ctx)
        if run is not None:
            self.run.log(run, log_time=0)
        self.frames = 0
        self.never_wait = never_wait  # on the robot: an image the encoder has no room for
        self.images_dropped = 0       # is dropped, rather than hold up the tick loop
        mount = camera.mounting
        q = quaternion_from_matrix(camera_rotation(mount.pitch_rad, mount.roll_rad))
        self.mount_rotation = Quaternion(x=q[0], y=q[1], z=q[2], w=q[3])
        length, width = arena
        h, t = 0.15, 0.02  # wall height and thickness as drawn, m
        walls = [((length / 2, -width / 2 - t / 2), (length, t)),
                 ((length / 2, width / 2 + t / 2), (length, t)),
                 ((-t / 2, 0.0), (t, width)), ((length + t / 2, 0.0), (t, width))]
        grey = _color((0.6, 0.6, 0.6, 1.0))
        self.walls = SceneEntity(frame_id="world", id="walls", cubes=[
            CubePrimitive(pose=Pose(position=Vector3(x=x, y=y, z=h / 2), orientation=_yaw(0.0)),
                          size=Vector3(x=sx, y=sy, z=h), color=grey)
            for (x, y), (sx, sy) in walls])
        self.jobs: queue.Queue[tuple[float, np.ndarray] | None] = queue.Queue(maxsize=64)
        self.encoder = threading.Thread(target=self._encode, name="mcap-jpeg", daemon=True)
        self.encoder.start()

    @property
    def port(self) -> int | None:
        """The live view's port, or None when not serving."""
        return None if self.server is None else self.server.port

    # -- images ------------------------------------------------------------------------
    def frame(self, now: float, frame: Frame) -> None:
        """A new camera frame: queued for JPEG every ``image_every`` frames (0: none)."""
        self.frames += 1
        every = self.settings.image_every
        if every and (self.frames - 1) % every == 0:
            try:
                self.jobs.put((now, frame.color), block=not self.never_wait)
            except queue.Full:
                self.images_dropped += 1
            if self.depth is not None:  # the channel exists when log.depth is on
                d = np.ascontiguousarray(frame.depth, dtype=np.uint16)
                self.depth.log(RawImage(timestamp=_stamp(now), frame_id="camera",
                                        width=d.shape[1], height=d.shape[0], encoding="16UC1",
                                        step=d.shape[1] * 2, data=d.tobytes()),
                               log_time=self._ns(now))

    def _encode(self) -> None:
        """Worker thread: scale and JPEG-encode queued colour images, then log them."""
        k, c = self.settings.image_scale, self.camera
        size = (max(1, round(c.width * k)), max(1, round(c.height * k)))
        while (job := self.jobs.get()) is not None:
            now, color = job
            small = color if k == 1.0 else cv2.resize(color, size, interpolation=cv2.INTER_AREA)
            quality = [cv2.IMWRITE_JPEG_QUALITY, self.settings.jpeg_quality]
            ok, jpeg = cv2.imencode(".jpg", small, quality)
            if ok:
                self.image.log(CompressedImage(timestamp=_stamp(now), frame_id="camera",
                                               data=jpeg.tobytes(), format="jpeg"),
                               log_time=self._ns(now))
                self._calibration(now, small.shape[1], small.shape[0])

    def _calibration(self, now: float, width: int, height: int) -> None:
        c, k = self.camera, width / self.camera.width
        fx, fy, cx, cy = c.fx * k, c.fy * k, c.cx * k, c.cy * k
        self.calibration.log(CameraCalibration(
            timestamp=_stamp(now), frame_id="camera", width=width, height=height,
            distortion_model="plumb_bob", D=[0.0] * 5, K=[fx, 0, cx, 0, fy, cy, 0, 0, 1],
            R=[1, 0, 0, 0, 1, 0, 0, 0, 1], P=[fx, 0, cx, 0, 0, fy, cy, 0, 0, 0, 1, 0]),
            log_time=self._ns(now))

    # -- one tick ------------------------------------------------------------------------
    @staticmethod
    def _ns(now: float) -> int:
        return max(0, round(now * 1e9))

    def tick(self, v: TickView) -> None:
        """Writes one tick's channels."""
        ns, ts = self._ns(v.now), _stamp(v.now)
        self._transforms(v, ns, ts)
        obs = v.observation
        balls = [] if obs is None else [(color, b) for color in COLORS
                                        for b in getattr(obs, color)]
        d = self.ball_d
        self.detections.log(SceneUpdate(entities=[SceneEntity(
            timestamp=ts, frame_id="robot", id="detections", spheres=[SpherePrimitive(
                pose=Pose(position=Vector3(x=b.x, y=b.y, z=d / 2), orientation=_yaw(0.0)),
                size=Vector3(x=d, y=d, z=d), color=_color(BALL_RGBA[color]))
                for color, b in balls])]), log_time=ns)
        self._annotations(balls, ns, ts)
        self._arena(v.balls, ns, ts)
        self._uncertainty(v, ns, ts)
        self._model(v, ns, ts)
        names = ("forward", "left", "turn", "roller", "lift")
        self.command.log({**dict(zip(names, v.command, strict=True)),
                          "filtered_by": list(v.filtered_by)}, log_time=ns)
        self.tree.log({"running": list(v.running), "doing": v.doing, "statuses": v.statuses},
                      log_time=ns)
        if v.mission:
            self.mission.log(v.mission, log_time=ns)
        age = None if obs is None else round(v.now - obs.arrival, 4)
        self.health.log({"link_healthy": v.link_healthy, "observation_age_s": age,
                         "frames": self.frames, "images_dropped": self.images_dropped},
                        log_time=ns)
        if obs is not None and obs.floor is not None:
            self.floor.log(obs.floor.summary(), log_time=ns)
        if v.record:
            self.ticks.log(v.record, log_time=ns)

    def _transforms(self, v: TickView, ns: int, ts: Timestamp) -> None:
        m, rotation = self.camera.mounting, self.mount_rotation
        obs = v.observation
        if obs is not None and obs.floor is not None and obs.floor.source != "configured":
            m = obs.floor.mounting(m)  # the camera where the floor shows it
            q = quaternion_from_matrix(camera_rotation(m.pitch_rad, m.roll_rad))
            rotation = Quaternion(x=q[0], y=q[1], z=q[2], w=q[3])
        transforms = [FrameTransform(
            timestamp=ts, parent_frame_id="robot", child_frame_id="camera",
            translation=Vector3(x=m.forward_m, y=m.left_m, z=m.height_m),
            rotation=rotation)]
        for frame_id, pose, channel in (("robot", v.pose, self.believed),
                                        ("robot_true", v.true_pose, self.true)):
            if pose is None:
                continue
            x, y, yaw = pose
            transforms.append(FrameTransform(
                timestamp=ts, parent_frame_id="world", child_frame_id=frame_id,
                translation=Vector3(x=x, y=y, z=0.0), rotation=_yaw(yaw)))
            channel.log(PoseInFrame(timestamp=ts, frame_id="world", pose=Pose(
                position=Vector3(x=x, y=y, z=0.0), orientation=_yaw(yaw))), log_time=ns)
        self.tf.log(FrameTransforms(transforms=transforms), log_time=ns)

    def _annotations(self, balls: list[tuple[str, Any]], ns: int, ts: Timestamp) -> None:
        """Where each confirmed ball falls in the (scaled) image, as a circle."""
        circles = []
        if balls:
            k, c = self.settings.image_scale, self.camera
            pts = np.array([[b.x, b.y, self.ball_d / 2] for _, b in balls])
            cam = robot_to_camera(pts, c.mounting)
            uv = project(c.intrinsics, cam) * k
            for (color, b), (u, v), z in zip(balls, uv, cam[:, 2], strict=True):
                if z <= 0:
                    continue
                rgba = BALL_RGBA[color]
                circles.append(CircleAnnotation(
                    timestamp=ts, position=Point2(x=float(u), y=float(v)),
                    diameter=max(4.0, 2 * b.radius_px * k), thickness=2.0,
                    outline_color=_color(rgba), fill_color=_color((*rgba[:3], 0.0))))
        self.annotations.log(ImageAnnotations(circles=circles), log_time=ns)

    def _uncertainty(self, v: TickView, ns: int, ts: Timestamp) -> None:
        """The believed pose's 2σ ellipse on the floor: the robot is truly inside it, mostly."""
        if v.pose is None or v.pose_cov is None:
            return
        major, minor, angle = ellipse(v.pose_cov, 2.0)
        self.uncertainty.log(SceneUpdate(entities=[SceneEntity(
            timestamp=ts, frame_id="world", id="pose_2sigma", cylinders=[CylinderPrimitive(
                pose=Pose(position=Vector3(x=v.pose[0], y=v.pose[1], z=0.005),
                          orientation=_yaw(angle)),
                size=Vector3(x=2 * max(major, 0.005), y=2 * max(minor, 0.005), z=0.01),
                bottom_scale=1.0, top_scale=1.0, color=_color((1.0, 0.6, 0.0, 0.35)))])]),
            log_time=ns)

    def _model(self, v: TickView, ns: int, ts: Timestamp) -> None:
        """Each ball on the floor as the ball model holds it: its 2σ ellipse, in its colour."""
        cylinders = []
        for b in v.mission.get("balls", ()):
            if b["state"] == "in":
                continue
            major, minor, angle = ellipse(b["cov"], 2.0)
            cylinders.append(CylinderPrimitive(
                pose=Pose(position=Vector3(x=b["place"][0], y=b["place"][1], z=0.004),
                          orientation=_yaw(angle)),
                size=Vector3(x=2 * max(major, 0.005), y=2 * max(minor, 0.005), z=0.008),
                bottom_scale=1.0, top_scale=1.0,
                color=_color((*BALL_RGBA[b["colour"]][:3], 0.3))))
        self.model.log(SceneUpdate(entities=[SceneEntity(
            timestamp=ts, frame_id="world", id="ball_model", cylinders=cylinders)]),
            log_time=ns)

    def _arena(self, balls: Sequence[ArenaBall], ns: int, ts: Timestamp) -> None:
        """The walls and the balls on the floor, written every tick.

        The walls and the balls on the floor, every tick: a panel opened or seeked at any
        time shows the whole arena.
        """
        d = self.ball_d
        entities = [self.walls, SceneEntity(timestamp=ts, frame_id="world", id="balls", spheres=[
            SpherePrimitive(pose=Pose(position=Vector3(x=b.x, y=b.y, z=d / 2),
                                      orientation=_yaw(0.0)),
                            size=Vector3(x=d, y=d, z=d),
                            color=_color((*BALL_RGBA[b.color][:3], 0.35)))
            for b in balls if b.state == "floor"])]
        self.scene.log(SceneUpdate(entities=entities), log_time=ns)

    def close(self) -> None:
        """Finish the images still queued, the file and the server."""
        self.jobs.put(None)
        self.encoder.join()
        if self.writer is not None:
            self.writer.close()
        if self.server is not None:
            self.server.stop()


def foxglove_layout() -> str:
    """The Foxglove layout in docs/: arena, image, tree and commands.

    The layout in docs/: the 3-D arena with what was detected, the image with its
    detections, the tree's running path and the commands over time.
    """
    import foxglove.layouts as fl

    three_d = fl.ThreeDeePanel(title="Arena (world)", config=fl.ThreeDeeConfig(
        fixed_frame="world", follow_tf="world"))
    image = fl.ImagePanel(title="Camera", config=fl.ImageConfig(image_mode=fl.ImageModeConfig(
        image_topic="/camera/image", calibration_topic="/camera/calibration",
        annotations={"/camera/detections": fl.ImageAnnotationSettings(visible=True)})))
    tree = fl.RawMessagesPanel(title="Tree", config=fl.RawMessagesConfig(
        topic_path="/tree", expansion="all"))
    commands = fl.PlotPanel(title="Command", config=fl.PlotConfig(paths=[
        fl.PlotSeries(value=f"/command.{axis}") for axis in ("forward", "left", "turn")],
        show_legend=True))
    right = fl.SplitContainer(direction="column", items=[
        fl.SplitItem(proportion=3, content=image), fl.SplitItem(proportion=2, content=tree),
        fl.SplitItem(proportion=2, content=commands)])
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=3, content=three_d),
        fl.SplitItem(proportion=2, content=right)])).to_json()
