"""Writing RealSense recordings from synthetic frames, in both formats the SDK reads.

Writing RealSense recordings from synthetic frames: ``.db3`` through the SDK's own
recorder on a software device, and ROS 1 ``.bag`` (the RealSense Viewer's older format)
written offline with ``rosbags`` in the layout librealsense's ROS 1 reader expects.

The tests use these to make recordings with known ball poses and play them back through
the real pyrealsense2 pipeline.
"""

from __future__ import annotations

import gc
import struct
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from corral.perception.frame import Intrinsics

Pair = tuple[np.ndarray, np.ndarray]  # (colour BGR uint8, depth uint16)


@dataclass(frozen=True)
class StreamSpec:
    """The two streams of a recording.

    Depth sits ``depth_offset_m`` (x, y, z) from colour in the colour camera's optical frame,
    with parallel axes: p_depth = p_colour - offset.
    """

    color: Intrinsics
    depth: Intrinsics
    color_format: Literal["bgr8", "rgb8", "yuyv"]
    depth_scale_m: float
    fps: int
    depth_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0)


def _rs_intrinsics(rs: Any, intr: Intrinsics) -> Any:
    """``intr`` as pyrealsense2's intrinsics (``rs``: the module, imported by the caller)."""
    i = rs.intrinsics()
    i.width, i.height = intr.width, intr.height
    i.fx, i.fy, i.ppx, i.ppy = intr.fx, intr.fy, intr.cx, intr.cy
    i.model = rs.distortion.none
    i.coeffs = [0.0] * 5
    return i


def bgr_to_yuyv(bgr: np.ndarray) -> np.ndarray:
    """BGR → packed YUYV (Y0 U Y1 V per pixel pair, H × W × 2), the camera's raw colour."""
    import cv2

    yuv = cv2.cvtColor(bgr, cv2.COLOR_BGR2YUV).astype(np.uint16)
    out = np.empty((bgr.shape[0], bgr.shape[1], 2), np.uint8)
    out[:, :, 0] = yuv[:, :, 0]
    out[:, 0::2, 1] = (yuv[:, 0::2, 1] + yuv[:, 1::2, 1] + 1) // 2
    out[:, 1::2, 1] = (yuv[:, 0::2, 2] + yuv[:, 1::2, 2] + 1) // 2
    return out


BYTES_PER_PIXEL = {"bgr8": 3, "rgb8": 3, "yuyv": 2}


def _color_bytes(bgr: np.ndarray, fmt: str) -> np.ndarray:
    if fmt == "yuyv":
        return bgr_to_yuyv(bgr)
    return np.ascontiguousarray(bgr[:, :, ::-1] if fmt == "rgb8" else bgr)


def write_db3(path: str | Path, frames: Iterable[Pair], spec: StreamSpec) -> int:
    """Record ``frames`` into a ROS 2 ``.db3`` with ``rs.recorder``; returns frames written."""
    import pyrealsense2 as rs

    dev = rs.software_device()
    depth_sensor, color_sensor = dev.add_sensor("Stereo Module"), dev.add_sensor("RGB Camera")
    profiles = []
    for sensor, kind, intr, fmt, bpp, uid in (
            (depth_sensor, rs.stream.depth, spec.depth, rs.format.z16, 2, 1),
            (color_sensor, rs.stream.color, spec.color, getattr(rs.format, spec.color_format),
             BYTES_PER_PIXEL[spec.color_format], 2)):
        vs = rs.video_stream()
        vs.type, vs.index, vs.uid = kind, 0, uid
        vs.width, vs.height, vs.fps, vs.bpp, vs.fmt = intr.width, intr.height, spec.fps, bpp, fmt
        vs.intrinsics = _rs_intrinsics(rs, intr)
        profiles.append(sensor.add_video_stream(vs))
    depth_sensor.add_read_only_option(rs.option.depth_units, spec.depth_scale_m)
    ext = rs.extrinsics()
    ext.rotation = [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]
    ext.translation = list(spec.depth_offset_m)  # depth → colour: p_c = p_d + offset
    profiles[0].register_extrinsics_to(profiles[1], ext)

    rec = rs.recorder(str(path), dev)
    rec_sensors = rec.query_sensors()
    for s in rec_sensors:
        s.open(s.get_stream_profiles())
        s.start(lambda f: None)
    count = 0
    for i, (bgr, depth) in enumerate(frames):
        stamp_ms = i * 1000.0 / spec.fps
        for sensor, profile, pixels, bpp in (
                (depth_sensor, profiles[0], np.ascontiguousarray(depth, dtype=np.uint16), 2),
                (color_sensor, profiles[1], _color_bytes(bgr, spec.color_format),
                 BYTES_PER_PIXEL[spec.color_format])):
            f = rs.software_video_frame()
            f.pixels, f.bpp = pixels, bpp
            f.stride = pixels.shape[1] * bpp
            f.timestamp, f.domain, f.frame_number = stamp_ms, rs.timestamp_domain.hardware_clock, i
            f.profile = profile.as_video_stream_profile()
            if sensor is depth_sensor:
                f.depth_units = spec.depth_scale_m
            sensor.on_video_frame(f)
        count += 1
    rec.pause()
    for s in rec_sensors:
        s.stop()
        s.close()
    del rec_sensors, s, rec
    gc.collect()
    return count


# --- ROS 1 .bag -----------------------------------------------------------------------------

_STREAM_INFO = "uint32 fps\nstring encoding\nbool is_recommended\n"


@dataclass(frozen=True)
class BagStyle:
    """How a ROS 1 bag differs from the plainest one, as genuine recordings do.

    ``file_version`` 3 or 4; ``extras`` adds what RealSense Viewer writes beside the images
    (dozens of option topics, names with spaces, post-processing topics, more device
    info); ``time_base_s`` puts every message and stamp at system time (the header stays
    at 0); ``color_frames`` False declares the colour stream but writes none of its
    frames; ``drop`` lists frame indices whose colour image is missing (a dropped frame);
    ``extrinsics`` False leaves out the colour stream's transform to depth.
    """

    file_version: int = 3
    extras: bool = False
    time_base_s: float = 0.0
    color_frames: bool = True
    drop: frozenset[int] = frozenset()
    extrinsics: bool = True


_EXTRA_OPTIONS = ("Exposure", "Gain", "Enable Auto Exposure", "Visual Preset", "Laser Power",
                  "Emitter Enabled", "Frames Queue Size", "Error Polling Enabled",
                  "Output Trigger Enabled", "Stereo Baseline", "Global Time "
                  "Enabled", "Inter Cam Sync Mode", "Emitter On Off", "Asic Temperature",
                  "Projector Temperature", "Hdr Enabled", "Sequence Size")
_POST_PROCESSING = ("Decimation Filter", "Spatial Filter", "Temporal Filter",
                    "Hole Filling Filter", "Threshold Filter")


def write_bag(path: str | Path, frames: Iterable[Pair], spec: StreamSpec,
              style: BagStyle = BagStyle()) -> int:
    """Writes a ROS 1 ``.bag`` that librealsense plays back.

    Write a ROS 1 ``.bag`` that librealsense plays back; uncompressed, because its
    reader fails on LZ4 chunks written by rosbags and crashes on BZ2.
    """
    from rosbags.interfaces import Connection
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    ts = get_typestore(Stores.ROS1_NOETIC)
    ts.register(get_types_from_msg(_STREAM_INFO, "realsense_msgs/msg/StreamInfo"))
    T = ts.types  # noqa: N806
    path = Path(path)
    path.unlink(missing_ok=True)
    conns: dict[str, Connection] = {}
    with Writer(path) as writer:
        def put(topic: str, msgtype: str, msg: object, t_ns: int, extra: bytes = b"") -> None:
            if topic not in conns:
                conns[topic] = writer.add_connection(topic, msgtype, typestore=ts)
            writer.write(conns[topic], t_ns, bytes(ts.serialize_ros1(msg, msgtype)) + extra)

        kv, string = "diagnostic_msgs/msg/KeyValue", "std_msgs/msg/String"
        f32 = "std_msgs/msg/Float32"
        put("/file_version", "std_msgs/msg/UInt32",
            T["std_msgs/msg/UInt32"](data=style.file_version), 1)
        info = [("Name", "Intel RealSense D435 (corral synthetic)"),
                ("Serial Number", "000000000000"), ("Product Id", "0B07")]
        if style.extras:
            info += [("Firmware Version", "05.13.00.50"), ("Physical Port", "/sys/usb/2-1"),
                     ("Debug Op Code", "15"), ("Advanced Mode", "YES"),
                     ("Product Line", "D400"), ("Usb Type Descriptor", "3.2"),
                     ("Recommended Firmware Version", "05.13.00.50")]
        for key, value in info:
            put("/device_0/info", kv, T[kv](key=key, value=value), 1)
        streams = ((0, "Stereo Module", "Depth", spec.depth, "mono16", (0.0, 0.0, 0.0)),
                   (1, "RGB Camera", "Color", spec.color, spec.color_format,
                    spec.depth_offset_m))
        header = T["std_msgs/msg/Header"]
        time = T["builtin_interfaces/msg/Time"]
        for sensor, name, stream, intr, enc, offset in streams:
            base = f"/device_0/sensor_{sensor}"
            put(f"{base}/info", kv, T[kv](key="Name", value=name), 1)
            prefix = f"{base}/{stream}_0"
            put(f"{prefix}/info", "realsense_msgs/msg/StreamInfo",
                T["realsense_msgs/msg/StreamInfo"](fps=spec.fps, encoding=enc,
                                                   is_recommended=True), 1)
            k = np.array([intr.fx, 0, intr.cx, 0, intr.fy, intr.cy, 0, 0, 1], dtype=np.float64)
            cinfo = T["sensor_msgs/msg/CameraInfo"](
                header=header(seq=0, stamp=time(sec=0, nanosec=0), frame_id="0"),
                height=intr.height, width=intr.width, distortion_model="None",
                D=np.zeros(5), K=k, R=np.eye(3).ravel(), P=np.zeros(12), binning_x=0,
                binning_y=0, roi=T["sensor_msgs/msg/RegionOfInterest"](
                    x_offset=0, y_offset=0, height=0, width=0, do_rectify=False))
            put(f"{prefix}/info/camera_info", "sensor_msgs/msg/CameraInfo", cinfo, 1)
            # extrinsics to the reference (the depth stream); identity rotation, whose
            # librealsense quaternion (column-major, w negated) is (0, 0, 0, -1)
            vec, quat = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"]
            if sensor == 1 and not style.extrinsics:
                continue
            put(f"{prefix}/tf/0", "geometry_msgs/msg/Transform",
                T["geometry_msgs/msg/Transform"](translation=vec(x=offset[0], y=offset[1],
                                                                 z=offset[2]),
                                                 rotation=quat(x=0.0, y=0.0, z=0.0, w=-1.0)),
                1)
            if style.extras:
                _put_extras(put, T, base, name)
        opt = "/device_0/sensor_0/option/Depth_Units"
        put(f"{opt}/value", f32, T[f32](data=spec.depth_scale_m), 1)
        put(f"{opt}/description", string, T[string](data="Number of meters represented by a "
                                                         "single depth unit"), 1)
        count = 0
        for i, (bgr, depth) in enumerate(frames):
            _put_frame(put, T, spec, style, i, bgr, depth)
            count += 1
    return count


def _put_extras(put: Callable[..., None], T: Any, base: str, name: str) -> None:  # noqa: N803
    """The option and post-processing topics a real camera's recording carries."""
    string, f32 = "std_msgs/msg/String", "std_msgs/msg/Float32"
    for option in _EXTRA_OPTIONS:
        opt = f"{base}/option/{option}"
        put(f"{opt}/value", f32, T[f32](data=1.0), 1)
        put(f"{opt}/description", string, T[string](data=f"{option} of {name}"), 1)
    for k_pp, block in enumerate(_POST_PROCESSING):
        put(f"{base}/post_processing", string, T[string](data=block), 1)
        put(f"{base}/post_processing/{k_pp}/option/Filter Magnitude/value", f32,
            T[f32](data=2.0), 1)


def _put_frame(put: Callable[..., None], T: Any, spec: StreamSpec, style: BagStyle,  # noqa: N803
               i: int, bgr: np.ndarray, depth: np.ndarray) -> None:
    """Frame ``i``'s images (depth, and colour unless dropped) with their metadata."""
    kv, image = "diagnostic_msgs/msg/KeyValue", T["sensor_msgs/msg/Image"]
    header, time = T["std_msgs/msg/Header"], T["builtin_interfaces/msg/Time"]
    base_ns = int(round(style.time_base_s * 1e9))
    stamp_ns = base_ns + int(round(i * 1e9 / spec.fps))
    t_ns = stamp_ns + 2  # frames come after the static info at time 1 ns
    sec, nsec = divmod(stamp_ns, 1_000_000_000)
    images = [(0, "Depth", "mono16", np.ascontiguousarray(depth, dtype="<u2"),
               spec.depth_scale_m)]
    if style.color_frames and i not in style.drop:
        images.append((1, "Color", spec.color_format, _color_bytes(bgr, spec.color_format), 0.0))
    for sensor, stream, enc, pixels, units in images:
        prefix = f"/device_0/sensor_{sensor}/{stream}_0"
        msg = image(header=header(seq=i, stamp=time(sec=sec, nanosec=nsec), frame_id="0"),
                    height=pixels.shape[0], width=pixels.shape[1], encoding=enc,
                    is_bigendian=0, step=pixels.shape[1] * pixels.itemsize * (
                        pixels.shape[2] if pixels.ndim == 3 else 1),
                    data=pixels.reshape(-1).view(np.uint8))
        # RealSense's Image carries a trailing float32 depth_units
        put(f"{prefix}/image/data", "sensor_msgs/msg/Image", msg, t_ns, struct.pack("<f", units))
        md = f"{prefix}/image/metadata"
        for key, value in (("timestamp_domain", "System Time" if base_ns else "Hardware Clock"),
                           ("system_time", str(stamp_ns // 1_000_000))):
            put(md, kv, T[kv](key=key, value=value), t_ns)
