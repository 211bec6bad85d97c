"""corral calibrate on recordings rendered under other lights: the default thresholds miss
balls there; after calibration `corral perceive --config overlay.yaml` finds every ball in
view within 4 m, and nothing else."""

from __future__ import annotations

import json
import math
import subprocess

import numpy as np
import pytest

from corral.perception.calibrate import clear_of, hues_overlap
from corral.perception.geometry import project, robot_to_camera
from corral.perception.recording import write_db3
from tests.command import CORRAL
from tests.synthetic import SCENES, frames, spec

# (gain per B, G, R channel, added B, G, R): each a room where the 2019 thresholds fail
LIGHTS = {"warm cast": ((0.70, 0.85, 1.00), (0, 25, 50)),
          "dim room": ((0.40, 0.40, 0.40), (0, 0, 0)),
          "cold cast": ((1.30, 1.05, 0.55), (0, 0, 0)),
          "strong warm cast": ((0.50, 0.75, 1.00), (0, 30, 70))}
MATCH_M = 0.20  # a detection this near a true ball of its colour is that ball
IN_VIEW_M = 4.0


def _lit(bgr: np.ndarray, light) -> np.ndarray:
    gain, add = light
    return np.clip(bgr.astype(float) * np.array(gain) + np.array(add), 0, 255).astype(np.uint8)


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    from corral.trees.settings import load_settings
    settings = load_settings()
    base = list(frames(settings, separate_depth=False))
    paths = {}
    for name, light in LIGHTS.items():
        path = tmp_path_factory.mktemp("light") / f"{name.replace(' ', '-')}.db3"
        write_db3(path, ((_lit(c, light), d) for c, d in base), spec(settings, False, "bgr8"))
        paths[name] = path
    return paths


def _in_view(settings, scene) -> list[tuple[str, tuple[float, float]]]:
    """The true balls the camera sees whole, within 4 m (the hidden one of a pair in line
    is not in view)."""
    cam, r = settings.camera, settings.detector.ball_diameter_m / 2
    seen = []
    for color, (x, y) in scene.truth():
        if math.hypot(x, y) > IN_VIEW_M:
            continue
        c = robot_to_camera(np.array([[x, y, r]]), cam.mounting)
        if c[0, 2] <= 0:
            continue
        u, v = project(cam.intrinsics, c)[0]
        margin = cam.fx * r / c[0, 2]
        if margin <= u < cam.width - margin and margin <= v < cam.height - margin:
            seen.append((color, (x, y)))
    if scene.inline:  # the far ball of the two in line is hidden behind the near one
        blues = [b for b in seen if b[0] == "blue"]
        seen.remove(max(blues, key=lambda b: math.hypot(*b[1])))
    return seen


def _perceive(path, *extra) -> list[dict]:
    proc = subprocess.run([*CORRAL, "perceive", "--bag", str(path),
                           "--json", *extra], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return [json.loads(line) for line in proc.stdout.splitlines()]


def _score(settings, detections: list[dict]) -> tuple[int, int]:
    """(balls in view missed, detections that are no true ball) over the recording."""
    missed = false = 0
    for scene, det in zip(SCENES, detections, strict=True):
        truth = scene.truth()
        for color, p in _in_view(settings, scene):
            missed += not any(math.dist(p, q) <= MATCH_M for q in det[color])
        for color in ("blue", "red", "green"):
            for q in det[color]:
                false += not any(c == color and math.dist(p, q) <= MATCH_M for c, p in truth)
    return missed, false


@pytest.mark.parametrize("light", list(LIGHTS))
def test_calibration_finds_every_ball_the_defaults_miss(settings, recordings, light,
                                                        tmp_path):
    path = recordings[light]
    before = _score(settings, _perceive(path))
    assert before[0] > 0, f"the default thresholds already find every ball under {light}"
    overlay = tmp_path / "overlay.yaml"
    proc = subprocess.run([*CORRAL, "calibrate", "--bag", str(path),
                           "--out", str(overlay)], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "before" in proc.stdout and (tmp_path / "overlay-masks.png").stat().st_size > 1000
    after = _score(settings, _perceive(path, "--config", str(overlay)))
    print(f"\n{light}: missed/false before {before}, after {after}")
    assert after == (0, 0), f"after calibration: {after[0]} missed, {after[1]} false"
    ranges = _ranges(overlay)
    for a in ranges:
        for b in ranges:
            assert a == b or not hues_overlap(ranges[a], ranges[b]), (a, b, ranges)


def _ranges(overlay) -> dict:
    import yaml

    from corral.perception.detector import HsvRange
    data = yaml.safe_load(overlay.read_text())["detector"]
    return {c: HsvRange(**data[c]) for c in ("blue", "red", "green")}


def test_hue_ranges_that_overlap_are_told_and_narrowed():
    from corral.perception.detector import HsvRange
    blue = HsvRange(91, 12, 100, 255, 60, 255)  # wraps through red: the bad fit
    red = HsvRange(169, 8, 134, 255, 106, 255)
    assert hues_overlap(blue, red) and hues_overlap(red, blue)
    assert not hues_overlap(HsvRange(100, 121, 0, 255, 0, 255), red)
    narrowed = clear_of(blue, [red], 110.0)
    assert narrowed is not None and (narrowed.h_min, narrowed.h_max) == (91, 168)
    assert clear_of(blue, [red], 2.0) is None  # its centre is red's


@pytest.mark.parametrize("off", [(2.5, 1.5, 0.015), (-3.0, -2.0, -0.02)],
                         ids=["2.5° down, rolled left, high", "3° up, rolled right, low"])
def test_calibration_fits_the_mounting_from_the_floor(settings, tmp_path, off):
    from tests.synthetic import off_mounting
    path = tmp_path / "off.db3"
    write_db3(path, frames(settings, separate_depth=False, mount=off_mounting(settings, *off)),
              spec(settings, False, "bgr8"))
    overlay = tmp_path / "overlay.yaml"
    proc = subprocess.run([*CORRAL, "calibrate", "--bag", str(path),
                           "--out", str(overlay)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "configured 18.00°" in proc.stdout  # fitted against configured
    import yaml
    camera = yaml.safe_load(overlay.read_text())["camera"]
    pitch, roll, height = off
    assert abs(camera["pitch_deg"] - (18.0 + pitch)) <= 0.5
    assert abs(camera["roll_deg"] - roll) <= 0.5
    assert abs(camera["mount_height_m"] - (0.30 + height)) <= 0.01
    seen = subprocess.run([*CORRAL, "perceive", "--bag", str(path)],
                          capture_output=True, text=True, timeout=120)
    floor = [ln for ln in seen.stdout.splitlines() if ln.startswith("floor (fitted)")]
    assert len(floor) == 1, seen.stdout
    fitted_pitch = float(floor[0].split("pitch ")[1].split("°")[0])
    assert abs(fitted_pitch - (18.0 + pitch)) <= 0.5


def test_too_little_floor_to_fit_the_mounting_is_one_line(settings, tmp_path):
    """Depth only far away (the lower image empty): the colours are fitted, the mounting
    is not, and one line says so."""
    path = tmp_path / "nofloor.db3"
    base = list(frames(settings, separate_depth=False))
    blind = []
    for bgr, depth in base:
        depth = depth.copy()
        depth[depth.shape[0] // 2:] = 0  # no depth in the lower image
        blind.append((bgr, depth))
    write_db3(path, blind, spec(settings, False, "bgr8"))
    overlay = tmp_path / "o.yaml"
    proc = subprocess.run([*CORRAL, "calibrate", "--bag", str(path),
                           "--out", str(overlay)], capture_output=True, text=True, timeout=120)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("mounting")]
    assert len(lines) == 1 and "not fitted" in lines[0], proc.stdout + proc.stderr
    if proc.returncode == 0:
        assert "camera:" not in overlay.read_text()


def test_a_recording_without_balls_is_one_line(settings, tmp_path):
    empty = SCENES[0]
    assert not empty.balls
    path = tmp_path / "empty.db3"
    bgr, depth = next(frames(settings, separate_depth=False))
    write_db3(path, [(bgr, depth)] * 3, spec(settings, False, "bgr8"))
    proc = subprocess.run([*CORRAL, "calibrate", "--bag", str(path),
                           "--out", str(tmp_path / "o.yaml")], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
    assert "no ball found" in proc.stderr and not (tmp_path / "o.yaml").exists()


def test_a_file_that_is_no_recording_is_one_line(tmp_path):
    bad = tmp_path / "notes.bag"
    bad.write_text("not a recording")
    proc = subprocess.run([*CORRAL, "calibrate", "--bag", str(bad)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and str(bad) in proc.stderr
