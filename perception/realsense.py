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
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from corral.perception.frame import CameraSettings, Frame, Intrinsics


class CameraError(RuntimeError):
    """A camera or recording problem the user can fix; the message is one line."""


def import_rs() -> Any:
    """The pyrealsense2 module, or a one-line CameraError when it cannot be imported."""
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


# colour formats the sources convert to BGR, and how
_TO_BGR: dict[str, int | None] = {"bgr8": None, "rgb8": cv2.COLOR_RGB2BGR,
                                  "bgra8": cv2.COLOR_BGRA2BGR, "rgba8": cv2.COLOR_RGBA2BGR,
                                  "yuyv": cv2.COLOR_YUV2BGR_YUY2}


@dataclass(frozen=True)
class StreamInfo:
    """What a source's device says of itself and its colour stream (for ``corral check``)."""

    device: dict[str, str]  # name, serial, firmware, as far as the device tells
    color: Intrinsics
    fps: int


class _Pipeline:
    """What both sources share: SDK framesets into Frames, once each, drops counted.

    Shared part of both sources: turns the SDK's framesets into Frames, once each, and
    counts what it had to leave out (a colour frame number skipped, or a frameset with no
    depth) as dropped frames.
    """

    def __init__(self, rs: Any, pipe: Any, profile: Any, align: bool, name: str) -> None:
        self.rs, self.pipe = rs, pipe
        color = profile.get_stream(rs.stream.color)
        depth = profile.get_stream(rs.stream.depth)
        self.color_format = str(color.format()).split(".")[-1]
        if self.color_format not in _TO_BGR:
            raise CameraError(f"{name}: colour format {self.color_format} is not supported "
                              f"(expected one of {', '.join(_TO_BGR)})")
        self.color_intr, self.depth_intr = _intrinsics(color), _intrinsics(depth)
        try:
            self.depth_from_color = _extrinsics(color, depth)
        except RuntimeError as exc:  # a recording without the colour stream's transform
            raise CameraError(f"{name}: no colour-to-depth extrinsics ({exc}): depth cannot "
                              "be read at the balls' colour pixels") from None
        self.depth_scale = profile.get_device().first_depth_sensor().get_depth_scale()
        self.align = rs.align(rs.stream.color) if align else None
        self.device = profile.get_device()
        self.fps = color.fps()
        self.last_number = -1
        self.dropped = 0

    def stream_info(self) -> StreamInfo:
        """The device's name, serial number and firmware, and the colour stream."""
        device = {}
        for key, what in (("name", "name"), ("serial", "serial_number"),
                          ("firmware", "firmware_version")):
            info = getattr(self.rs.camera_info, what)
            if self.device.supports(info):
                device[key] = str(self.device.get_info(info))
        return StreamInfo(device, self.color_intr, self.fps)

    def to_frame(self, frames: Any) -> Frame | None:
        color = frames.get_color_frame()
        if not color or color.get_frame_number() <= self.last_number:
            return None  # the pipeline can hand out a previous frame again
        number = color.get_frame_number()
        if self.last_number >= 0:
            self.dropped += max(0, number - self.last_number - 1)
        self.last_number = number
        depth = self.align.process(frames).get_depth_frame() if self.align is not None \
            else frames.get_depth_frame()
        if not depth:
            self.dropped += 1
            return None
        # copies: a Frame must not pin the SDK's small frame pool, or playback drops frames
        pixels = np.asanyarray(color.get_data())
        if self.color_format == "yuyv":  # the SDK hands it out as one 16-bit value a pixel
            pixels = pixels.view(np.uint8).reshape(color.get_height(), color.get_width(), 2)
        code = _TO_BGR[self.color_format]
        bgr = pixels.copy() if code is None else cv2.cvtColor(pixels, code)
        extra: dict[str, Any] = {} if self.align is not None else {
            "depth_intrinsics": self.depth_intr, "depth_from_color": self.depth_from_color}
        return Frame(color=bgr, depth=np.asanyarray(depth.get_data()).copy(),
                     intrinsics=self.color_intr, depth_scale_m=self.depth_scale,
                     stamp=color.get_timestamp() / 1000.0, number=number, **extra)


class RealSenseCamera:
    """The live camera: colour and depth at the configured size and rate."""

    def __init__(self, camera: CameraSettings, align: bool = False, wait_ms: int = 200,
                 lost_s: float = 1.0) -> None:
        rs = import_rs()
        self._rs, self.wait_ms, self.lost_s = rs, wait_ms, lost_s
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
        self._p = _Pipeline(rs, pipe, profile, align, f"camera '{self.name}'")

    def stream_info(self) -> StreamInfo:
        """The device and its colour stream, as the SDK reports them."""
        return self._p.stream_info()

    def describe(self) -> str:
        """One line naming the camera, for the run's start."""
        i = self._p.color_intr
        return f"RealSense {self.name}: colour {i.width}×{i.height}, depth scale " \
               f"{self._p.depth_scale:g} m"

    def frames(self) -> Iterator[Frame]:
        """Frames as they come.

        Each wait is bounded; a camera that stays silent is asked whether it is still
        connected, and one that is gone ends in a CameraError.
        """
        silent = 0.0
        while True:
            ok, frames = self._p.pipe.try_wait_for_frames(self.wait_ms)
            if not ok:
                silent += self.wait_ms / 1000.0
                if silent >= self.lost_s and not self.connected():
                    raise CameraError(f"RealSense camera '{self.name}' was disconnected")
                continue
            silent = 0.0
            frame = self._p.to_frame(frames)
            if frame is not None:
                yield frame

    def connected(self) -> bool:
        """True while the device is still there."""
        return len(self._rs.context().query_devices()) > 0

    def close(self) -> None:
        """Stops the pipeline."""
        try:
            self._p.pipe.stop()
        except RuntimeError:  # already stopped by an unplugged device
            pass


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
        hint = " (an unfinished recording: its recorder was never stopped)" \
            if "unindexed" in lines[-1] else ""
        raise CameraError(f"{path}: not a readable RealSense recording: {lines[-1]}{hint}"
                          ) from None


def _sdk_message(msg: Any) -> str:
    """The text of an SDK log message (``rs.log_message`` has full() and raw())."""
    text = msg.raw() if hasattr(msg, "raw") else str(msg)
    return " ".join(str(text).split()) or "the RealSense SDK reported an error"


class Recording:
    """Playback of a recording: every frame once, in order, optionally in real time.

    Playback of a recording: every frame once, in order; with ``real_time`` paced by the
    recorded stamps, as the camera gave them (``corral run --camera``).

    The end is the SDK's end of stream. Real recordings drop frames and carry wall-clock or
    system-time durations, so a shortfall against duration × fps is no error: frames left
    out are counted in ``dropped``. What is an error, as one line naming the file: anything
    the SDK logs as an error during playback, and a file that gives no frame at all (a
    declared stream with no frames in it). The file plays from when ``frames`` is first
    read, so a consumer that starts late loses nothing.
    """

    def __init__(self, path: str | Path, align: bool = False, open_timeout_s: float = 20.0,
                 frame_timeout_ms: int = 2000, buffer_frames: int = 240,
                 real_time: bool = False, probed: bool = False) -> None:
        self.path = Path(path)
        # ``probed``: this file already opened cleanly in this process (a replay's next pass)
        self.info = {} if probed else probe(self.path, open_timeout_s)
        rs = import_rs()
        self._errors: list[str] = []
        rs.log_to_callback(rs.log_severity.error, self._on_sdk_log)
        cfg = rs.config()
        cfg.enable_device_from_file(str(self.path), repeat_playback=False)
        pipe = rs.pipeline()
        try:
            # The pace is set, and the playback paused, on the resolved device before it
            # starts; the reader resumes it. Started in real time and slowed after, a short
            # file played on while this process was busy (a loaded CI machine lost every
            # frame of a 3-frame file), and a replay lost its start before the loop read it.
            resolved = cfg.resolve(rs.pipeline_wrapper(pipe)).get_device().as_playback()
            resolved.set_real_time(real_time)
            resolved.pause()
            profile = pipe.start(cfg)
        except RuntimeError as exc:
            raise CameraError(f"{self.path}: {' '.join(str(exc).split())}") from None
        playback = profile.get_device().as_playback()
        if playback.is_real_time() != real_time:  # the started device is not the resolved one
            raise CameraError(f"{self.path}: the RealSense SDK did not keep the playback's "
                              "pace (a pyrealsense2 version this was not tried with?)")
        self.duration_s = playback.get_duration().total_seconds()
        self._playback, self._stopped = playback, rs.playback_status.stopped
        self._timeout, self._buffer = frame_timeout_ms, buffer_frames
        self._p = _Pipeline(rs, pipe, profile, align, str(self.path))
        self.count = 0

    def _on_sdk_log(self, severity: Any, msg: Any) -> None:
        """Called on an SDK thread: an exception raised here would abort the process."""
        try:
            self._errors.append(_sdk_message(msg))
        except BaseException:  # noqa: BLE001 - nothing may escape into the SDK
            self._errors.append("the RealSense SDK reported an error")

    @property
    def dropped(self) -> int:
        """Frames the file (or the SDK) left out, from gaps in the colour frame numbers."""
        return self._p.dropped

    def stream_info(self) -> StreamInfo:
        """The recorded device and its colour stream."""
        return self._p.stream_info()

    def describe(self) -> str:
        """One line naming the recording, for the run's start."""
        c, d = self._p.color_intr, self._p.depth_intr
        return (f"{self.path}: colour {c.width}×{c.height} {self._p.color_format}, depth "
                f"{d.width}×{d.height}, {self.duration_s:.2f} s")

    def _read(self, out: queue.Queue, stop: threading.Event) -> None:
        """Reader thread: takes each frameset from the SDK as soon as it comes.

        Playback drops frames when the pipeline is not drained quickly, even off real time,
        so a slow consumer (annotating, writing images) must not stand between it and the
        SDK.
        """
        waited_ms, step_ms = 0, min(100, self._timeout)
        try:
            self._playback.resume()  # from here on a stopped playback is the end of the file
            while not stop.is_set():
                ok, frames = self._p.pipe.try_wait_for_frames(step_ms)
                if not ok:  # the end: the SDK says it stopped, or nothing came for long
                    waited_ms += step_ms
                    if self._playback.current_status() == self._stopped or \
                            waited_ms >= self._timeout:
                        break
                    continue
                waited_ms = 0
                frame = self._p.to_frame(frames)
                if frame is not None:
                    out.put(frame)
        except Exception as exc:  # handed over to the consumer, raised there
            out.put(exc)
        out.put(None)

    def frames(self) -> Iterator[Frame]:
        """Every frame of the recording, once, in order."""
        out: queue.Queue = queue.Queue(maxsize=self._buffer)
        stop = threading.Event()
        reader = threading.Thread(target=self._read, args=(out, stop), daemon=True,
                                  name="recording-reader")
        reader.start()
        try:
            while (item := out.get()) is not None:
                if isinstance(item, CameraError):
                    raise item
                if isinstance(item, RuntimeError):
                    raise CameraError(f"{self.path}: playback failed after {self.count} "
                                      f"frames: {' '.join(str(item).split())}") from None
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
        if self.count == 0:
            raise CameraError(f"{self.path}: no frame with both colour and depth in "
                              f"{self._timeout / 1000:g} s (a declared stream holds no "
                              "frames?)")

    def close(self) -> None:
        """Stops the playback."""
        try:
            self._p.pipe.stop()
        except RuntimeError:
            pass


class Replay:
    """A recording played in real time as the robot's camera, optionally looped.

    A recording played in real time as the robot's camera (``corral run --camera``);
    with ``loop``, from the start again each time it ends.
    """

    def __init__(self, path: str | Path, loop: bool = False) -> None:
        self.path, self.loop = Path(path), loop
        self._first = Recording(self.path, real_time=True)  # bad files fail here, at once
        self.dropped = 0  # frames the file left out, over every pass

    def describe(self) -> str:
        """One line naming the recording played, for the run's start."""
        return self._first.describe() + (", looped" if self.loop else "")

    def frames(self) -> Iterator[Frame]:
        """The recording's frames in real time, again from the start with ``loop``."""
        rec: Recording | None = self._first
        while True:
            assert rec is not None
            try:
                yield from rec.frames()
            finally:
                self.dropped += rec.dropped
                rec.close()
            if not self.loop:
                return
            rec = Recording(self.path, real_time=True, probed=True)

    def close(self) -> None:
        """Stops the playback."""
        self._first.close()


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
