"""``corral check``: the pre-flight check on recordings, against a listener standing in for
the myRIO; one line per check, a failing line where something is off, no traceback."""

from __future__ import annotations

import socket
import subprocess
import threading

import pytest

from corral.perception.recording import write_db3
from corral.transport.codec import FRAME_BYTES, STOP, decode
from tests.command import corral
from tests.synthetic import frames, off_mounting, spec


def _check(*args: str) -> subprocess.CompletedProcess:
    return corral("check", *args, timeout=120)


@pytest.fixture(scope="module")
def recordings(settings, tmp_path_factory):
    out = {}
    for name, mount in (("good", None), ("pitched", off_mounting(settings, 2.5))):
        path = tmp_path_factory.mktemp("check") / f"{name}.db3"
        write_db3(path, frames(settings, False, mount=mount), spec(settings, False, "bgr8"))
        out[name] = path
    return out


def _received(listener) -> list[bytes]:
    """What the listener is sent on one connection, read on a thread."""
    got: list[bytes] = []

    def read() -> None:
        conn, _ = listener.accept()
        with conn:
            data = b""
            while chunk := conn.recv(4096):
                data += chunk
        got.append(data)
    thread = threading.Thread(target=read, daemon=True)
    thread.start()
    got.append(thread)  # type: ignore[arg-type]
    return got


def test_a_good_recording_and_a_listener_pass_and_only_stop_is_sent(settings, recordings,
                                                                     listener):
    got = _received(listener)
    port = listener.getsockname()[1]
    proc = _check("--camera", str(recordings["good"]), "--myrio", f"127.0.0.1:{port}")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stderr == ""
    lines = proc.stdout.splitlines()
    assert all(ln.split()[0] in {"ok", "warn"} for ln in lines), lines
    assert any(ln.startswith("ok   floor: pitch ") for ln in lines), lines
    assert any(ln.startswith("ok   link") for ln in lines)
    assert any(ln.startswith("warn roller: ") and "corral calibrate-intake" in ln
               for ln in lines)  # the default config: the roller not measured
    got[0].join(10)
    sent = got[1]
    assert len(sent) == FRAME_BYTES and decode(sent, settings.myrio.frame) == STOP


def test_a_camera_mounted_off_fails_naming_the_pitch(recordings, listener):
    _received(listener)
    port = listener.getsockname()[1]
    proc = _check("--camera", str(recordings["pitched"]), "--myrio", f"127.0.0.1:{port}")
    assert proc.returncode == 1 and proc.stderr == ""
    floor = [ln for ln in proc.stdout.splitlines() if " floor: " in ln]
    assert len(floor) == 1 and floor[0].startswith("fail") and "the pitch is off" in floor[0]
    assert "corral calibrate" in floor[0]  # the fix


def test_no_listener_fails_naming_the_link(recordings):
    with socket.create_server(("127.0.0.1", 0)) as gone:
        port = gone.getsockname()[1]  # nothing listens there once it is closed
    proc = _check("--camera", str(recordings["good"]), "--myrio", f"127.0.0.1:{port}")
    assert proc.returncode == 1 and proc.stderr == ""
    link = [ln for ln in proc.stdout.splitlines() if " link: " in ln]
    assert len(link) == 1 and link[0].startswith("fail") and f"127.0.0.1:{port}" in link[0]


def test_no_camera_is_a_failing_line_not_a_traceback(listener):
    _received(listener)
    port = listener.getsockname()[1]
    proc = _check("--myrio", f"127.0.0.1:{port}")
    assert proc.returncode == 1 and proc.stderr == ""
    first = proc.stdout.splitlines()[0]
    assert first.startswith("fail camera: no RealSense camera connected")


def test_the_check_says_whether_the_drive_and_the_roller_were_measured(settings, tmp_path):
    from corral.trees.settings import load_settings
    from corral.trees.tools.check import calibration_lines

    lines = [str(line) for line in calibration_lines(settings, settings)]
    assert [line.split(":")[0] for line in lines] == ["warn drive", "warn roller"]
    overlay = tmp_path / "robot.yaml"
    overlay.write_text("behaviours:\n  drive: {forward_full_mps: 0.47}\n"
                       "  intake: {prior_taken: [0.99, 0.97, 0.9, 0.6, 0.3],"
                       " prior_weight: [14, 13, 9, 8, 6]}\n")
    lines = [str(line) for line in calibration_lines(load_settings(overlay), settings)]
    assert lines[0].startswith("ok   drive: measured: forward 0.47 m/s")
    assert lines[1] == "ok   roller: measured: taken in 0.99, 0.97, 0.90, 0.60, 0.30 up to " \
        "0.15, 0.25, 0.35, 0.45, 0.55 m/s"

