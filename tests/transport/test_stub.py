"""``corral myrio-stub`` receives and prints frames sent by the real client."""

from __future__ import annotations

import subprocess

import pytest

from corral.transport.client import MyRioClient
from corral.transport.codec import MotionCommand
from tests.command import CORRAL
from tests.conftest import link_to


def test_stub_prints_frames_from_client(settings):
    proc = subprocess.Popen(
        [*CORRAL, "myrio-stub", "--port", "0", "--count", "4"],
        stdout=subprocess.PIPE, text=True)
    try:
        first = proc.stdout.readline()
        assert first.startswith("myrio-stub listening on 127.0.0.1:")
        port = int(first.rsplit(":", 1)[1])
        with MyRioClient(link_to(settings, port)) as client:
            lines = [proc.stdout.readline(), proc.stdout.readline()]  # connected, STOP
            assert lines[1].startswith("frame 1: forward=+0.000 left=+0.000 turn=+0.000")
            lines = []
            for cmd in (MotionCommand(forward=0.5), MotionCommand(left=-0.25),
                        MotionCommand(turn=0.125, lift=1.0)):
                client.send(cmd)
                line = proc.stdout.readline()
                while not line.startswith("frame"):
                    line = proc.stdout.readline()
                lines.append(line.strip())
        assert proc.wait(timeout=30) == 0
    finally:
        proc.kill()
    assert lines[0] == ("frame 2: forward=+0.500 left=+0.000 turn=+0.000 roller=+0.000 "
                        "lift=+0.000")
    assert "left=-0.250" in lines[1]
    assert "turn=+0.125" in lines[2] and "lift=+1.000" in lines[2]


@pytest.mark.parametrize("value", ["99999", "-1", "port"])
def test_a_bad_stub_port_is_one_line(value):
    proc = subprocess.run([*CORRAL, "myrio-stub", "--port", value],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert "--port: expected a port in 0-65535" in proc.stderr and repr(value) in proc.stderr


def test_stub_warns_when_frames_stop_for_longer_than_the_watchdog(settings):
    import socket

    from corral.transport.codec import STOP, encode
    proc = subprocess.Popen(
        [*CORRAL, "myrio-stub", "--port", "0", "--count", "2"],
        stdout=subprocess.PIPE, text=True)
    try:
        port = int(proc.stdout.readline().rsplit(":", 1)[1])
        with socket.create_connection(("127.0.0.1", port), timeout=10) as pc:
            pc.sendall(encode(STOP, settings.myrio.frame))
            assert proc.stdout.readline().startswith("client")
            assert proc.stdout.readline().startswith("frame 1:")
            # nothing more is sent: the next line is the watchdog's warning, once
            warning = proc.stdout.readline()
            assert warning.startswith("warning: no frame for 0.25 s"), warning
            pc.sendall(encode(MotionCommand(forward=0.5), settings.myrio.frame))
            assert proc.stdout.readline().startswith("frame 2: forward=+0.500")
        assert proc.wait(timeout=30) == 0
    finally:
        proc.kill()
