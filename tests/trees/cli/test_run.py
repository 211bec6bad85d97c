"""``corral run`` (trees/cli/run.py) from the command line: mistakes are one line."""

from __future__ import annotations

from tests.command import corral


def test_run_without_a_camera_is_one_line():
    proc = corral("run")
    assert proc.returncode == 2
    assert "no RealSense camera connected" in proc.stderr and "Traceback" not in proc.stderr
    assert "settings:" in proc.stdout
