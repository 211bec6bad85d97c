"""pyrealsense2 frame sources: a live camera and recording playback (.bag or .db3).

All SDK calls live here. A missing camera is reported in a fraction of a second (the SDK
itself would take 15 s to say so), and a recording is first opened in a child process with
a timeout, because a corrupt record header can hang the SDK at 100 % CPU.
"""

from __future__ import annotations

import json
import os
import queue
import subprocess
import sys
import threading
from collections.abc import Iterator
from datetime import timedelta
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from perception.frame import CameraSettings, Frame, Intrinsics


class CameraError(RuntimeError):
    """A camera or recording problem the user can fix; the message is one line."""


def import_rs() -> Any:
    try:
        import pyrealsense2 as rs
    except ImportError as exc:
        raise CameraError(
            f"cannot import pyrealsense2 ({exc}); install the system library with "
            "'apt-get install libusb-1.0-0' and the package with 'pip install pyrealsense2'"
        ) from None
    return rs


def _intrinsics(profile: Any) -> Intrinsics:
    i = profile.as_video_stream_profile().get_intrinsics()
    return Intrinsics(i.width, i.height, i.fx, i.fy, i.ppx, i.ppy)


def _extrinsics(src: Any, dst: Any) -> np.ndarray:
    """4×4 transform of points from ``src``'s optical frame to ``dst``'s."""
    e = src.get_extrinsics_to(dst)
    m = np.eye(4)
    m[:3, :3] = np.array(e.rotation).reshape(3, 3).T  # the SDK stores it column-major
    m[:3, 3] = e.translation
    return m


class _Pipeline:
    """Shared part of both sources: turns the SDK's framesets into Frames, once each."""

    def __init__(self, rs: Any, pipe: Any, profile: Any, align: bool) -> None:
        self.rs, self.pipe = rs, pipe
        color = profile.get_stream(rs.stream.color)
        depth = profile.get_stream(rs.stream.depth)
        self.color_format = str(color.format()).split(".")[-1]
        self.color_intr, self.depth_intr = _intrinsics(color), _intrinsics(depth)
        self.depth_from_color = _extrinsics(color, depth)
        self.depth_scale = profile.get_device().first_depth_sensor().get_depth_scale()
        self.align = rs.align(rs.stream.color) if align else None
        self.last_number = -1

    def to_frame(self, frames: Any) -> Frame | None:
        color = frames.get_color_frame()
        if not color or color.get_frame_number() <= self.last_number:
            return None  # the pipeline can hand out a previous frame again
        self.last_number = color.get_frame_number()
        # copies: a Frame must not pin the SDK's small frame pool, or playback drops frames
        pixels = np.asanyarray(color.get_data())
        bgr = cv2.cvtColor(pixels, cv2.COLOR_RGB2BGR) if self.color_format == "rgb8" \
            else pixels.copy()
        if self.align is not None:
            depth = self.align.process(frames).get_depth_frame()
            extra: dict[str, Any] = {}
        else:
            depth = frames.get_depth_frame()
            extra = {"depth_intrinsics": self.depth_intr,
                     "depth_from_color": self.depth_from_color}
        return Frame(color=bgr, depth=np.asanyarray(depth.get_data()).copy(),
                     intrinsics=self.color_intr, depth_scale_m=self.depth_scale,
                     stamp=color.get_timestamp() / 1000.0, number=self.last_number, **extra)


class RealSenseCamera:
    """The live camera: colour and depth at the configured size and rate."""

    def __init__(self, camera: CameraSettings, align: bool = False) -> None:
        rs = import_rs()
        devices = rs.context().query_devices()
        if len(devices) == 0:
            raise CameraError("no RealSense camera connected: plug one in "
                              "(or use 'corral sim' for the simulated robot)")
        self.name = devices[0].get_info(rs.camera_info.name)
        cfg = rs.config()
        cfg.enable_stream(rs.stream.color, camera.width, camera.height, rs.format.bgr8,
                          camera.fps)
        cfg.enable_stream(rs.stream.depth, camera.width, camera.height, rs.format.z16,
                          camera.fps)
        pipe = rs.pipeline()
        try:
            profile = pipe.start(cfg)
        except RuntimeError as exc:
            raise CameraError(f"RealSense camera '{self.name}' would not start: {exc}") from None
        self._p = _Pipeline(rs, pipe, profile, align)

    def describe(self) -> str:
        i = self._p.color_intr
        return f"RealSense {self.name}: colour {i.width}×{i.height}, depth scale " \
               f"{self._p.depth_scale:g} m"

    def frames(self) -> Iterator[Frame]:
        while True:
            frame = self._p.to_frame(self._p.pipe.wait_for_frames(5000))
            if frame is not None:
                yield frame

    def close(self) -> None:
        self._p.pipe.stop()


def probe(path: Path, timeout_s: float) -> dict[str, Any]:
    """Open ``path`` in a child process first: a file that hangs the SDK cannot hang us."""
    if not path.is_file():
        raise CameraError(f"{path}: no such recording")
    if path.suffix not in (".bag", ".db3"):
        raise CameraError(f"{path}: expected a RealSense recording ending in .bag or .db3")
    try:
        proc = subprocess.run([sys.executable, "-m", "perception.realsense", str(path)],
                              capture_output=True, text=True, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        raise CameraError(f"{path}: the RealSense SDK did not open it within {timeout_s:g} s "
                          "(corrupt file?)") from None
    try:  # the child prints its finding only once the file opened
        return json.loads(proc.stdout)
    except ValueError:
        lines = (proc.stderr or proc.stdout).strip().splitlines() or ["unreadable"]
        raise CameraError(f"{path}: not a readable RealSense recording: {lines[-1]}") from None


class Recording:
    """Playback of a recording, not in real time: every frame once, in order."""

    def __init__(self, path: str | Path, align: bool = False, open_timeout_s: float = 20.0,
                 frame_timeout_ms: int = 2000, buffer_frames: int = 240) -> None:
        self.path = Path(path)
        self.info = probe(self.path, open_timeout_s)
        rs = import_rs()
        self._errors: list[str] = []
        rs.log_to_callback(rs.log_severity.error, lambda sev, msg: self._errors.append(
            msg.get_message()))
        cfg = rs.config()
        cfg.enable_device_from_file(str(self.path), repeat_playback=False)
        pipe = rs.pipeline()
        try:
            profile = pipe.start(cfg)
        except RuntimeError as exc:
            raise CameraError(f"{self.path}: {exc}") from None
        playback = profile.get_device().as_playback()
        playback.pause()
        playback.set_real_time(False)
        playback.seek(timedelta(0))
        playback.resume()
        self.duration_s = playback.get_duration().total_seconds()
        self.fps = profile.get_stream(rs.stream.color).fps()
        self._timeout, self._buffer = frame_timeout_ms, buffer_frames
        self._p = _Pipeline(rs, pipe, profile, align)
        self.count = 0

    def describe(self) -> str:
        c, d = self._p.color_intr, self._p.depth_intr
        return (f"{self.path}: colour {c.width}×{c.height} {self._p.color_format}, depth "
                f"{d.width}×{d.height}, {self.duration_s:.2f} s")

    def _read(self, out: queue.Queue, stop: threading.Event) -> None:
        """Reader thread: takes each frameset from the SDK as soon as it comes. Playback
        drops frames when the pipeline is not drained quickly, even off real time, so a slow
        consumer (annotating, writing images) must not stand between it and the SDK."""
        try:
            while not stop.is_set():
                ok, frames = self._p.pipe.try_wait_for_frames(self._timeout)
                if not ok:
                    break
                frame = self._p.to_frame(frames)
                if frame is not None:
                    out.put(frame)
        except Exception as exc:  # handed over to the consumer, raised there
            out.put(exc)
        out.put(None)

    def frames(self) -> Iterator[Frame]:
        out: queue.Queue = queue.Queue(maxsize=self._buffer)
        stop = threading.Event()
        reader = threading.Thread(target=self._read, args=(out, stop), daemon=True,
                                  name="recording-reader")
        reader.start()
        try:
            while (item := out.get()) is not None:
                if isinstance(item, Exception):
                    raise item
                self.count += 1
                yield item
        finally:
            stop.set()
            while reader.is_alive():  # let a reader blocked on a full queue finish
                try:
                    out.get_nowait()
                except queue.Empty:
                    reader.join(0.05)
        if self._errors:
            raise CameraError(f"{self.path}: playback stopped after {self.count} frames: "
                              f"{self._errors[0]}")
        expected = int(round(self.duration_s * self.fps)) + 1
        if self.count < expected:
            raise CameraError(f"{self.path}: ended after {self.count} of {expected} frames "
                              "(truncated or corrupt)")

    def close(self) -> None:
        self._p.pipe.stop()


def _probe_main(path: str) -> int:
    """Child-process side of :func:`probe`: open, describe the streams, read one frameset."""
    rs = import_rs()
    cfg = rs.config()
    cfg.enable_device_from_file(path, repeat_playback=False)
    pipe = rs.pipeline()
    try:
        profile = pipe.start(cfg)
        streams = {str(s.stream_type()).split(".")[-1]: str(s.format()).split(".")[-1]
                   for s in profile.get_streams()}
        pipe.stop()
    except RuntimeError as exc:
        print(str(exc).splitlines()[0] if str(exc) else "the SDK refused it", file=sys.stderr)
        return 1
    if "color" not in streams or "depth" not in streams:
        print(f"needs a colour and a depth stream, found {sorted(streams)}", file=sys.stderr)
        return 1
    print(json.dumps({"streams": streams}))
    return 0


if __name__ == "__main__":
    code = _probe_main(sys.argv[1])
    sys.stdout.flush()
    os._exit(code)  # skip the SDK's teardown at exit, which now and then aborts
