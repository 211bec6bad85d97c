"""Fuzzing with hypothesis: the frame codec, the settings loader, the scenario loader,
``tree --status`` files and camera Frames. Each input either works or is refused with the
project's own error (a one-line message); nothing else may escape, and nothing may hang.
2,000 examples a target, derandomised so that the suite gives the same result every run."""

from __future__ import annotations

import math
import struct
import tempfile
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given
from hypothesis import settings as hsettings
from hypothesis import strategies as st

from corral.perception.detector import BadFrame, Detector
from corral.perception.frame import Frame, Intrinsics
from corral.perception.observation import Observation
from corral.sim.scenario import ScenarioError, parse
from corral.transport.codec import FRAME_BYTES, MotionCommand, decode, encode
from corral.trees.cli.tree import load_statuses
from corral.trees.mission import create_mission_tree
from corral.trees.settings import Settings, SettingsError, load_settings

FUZZ = hsettings(max_examples=2000, derandomize=True, deadline=None, database=None,
                 suppress_health_check=list(HealthCheck))
TMP = Path(tempfile.mkdtemp(prefix="corral-fuzz-"))
DEFAULTS = yaml.safe_load(Path("config/default.yaml").read_text())

scalars = st.one_of(st.none(), st.booleans(), st.integers(-10**6, 10**6),
                    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8))
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(st.text(max_size=6), inner, max_size=4)),
    max_leaves=8)


def _overlay_of(tree: dict) -> st.SearchStrategy:
    """Overlays that mostly name real keys, with any value, sometimes an unknown key."""
    keys = st.one_of(st.sampled_from(sorted(tree)), st.text(max_size=6))

    def value_for(key: str) -> st.SearchStrategy:
        sub = tree.get(key)
        return st.one_of(_overlay_of(sub), values) if isinstance(sub, dict) else values
    return st.dictionaries(keys, st.just(None), max_size=3).flatmap(
        lambda d: st.fixed_dictionaries({k: value_for(k) for k in d}))


@FUZZ
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=5, max_size=5))
def test_fuzz_encode_always_gives_a_safe_frame(settings_values):
    data = encode(MotionCommand(*settings_values), _fmap())
    assert len(data) == FRAME_BYTES
    out = struct.unpack("<24f", data)
    assert all(math.isfinite(v) and -1.0 <= v <= 1.0 for v in out)
    if not all(math.isfinite(v) for v in settings_values):
        assert not any(out)  # any non-finite value: STOP


@FUZZ
@given(st.binary(min_size=0, max_size=200))
def test_fuzz_decode_any_bytes(data):
    try:
        cmd = decode(data, _fmap())
    except ValueError:
        assert len(data) != FRAME_BYTES
        return
    assert all(math.isfinite(v) and -1.0 <= v <= 1.0 for v in cmd.values())


_SETTINGS: list[Settings] = []


def _fmap():
    if not _SETTINGS:
        _SETTINGS.append(load_settings())
    return _SETTINGS[0].myrio.frame


@FUZZ
@given(_overlay_of(DEFAULTS))
def test_fuzz_settings_overlays(overlay):
    path = TMP / "overlay.yaml"
    path.write_text(yaml.safe_dump(overlay, allow_unicode=True))
    try:
        load_settings(path)
    except SettingsError as exc:
        assert str(path) in str(exc) and "\n" not in str(exc)


@FUZZ
@given(st.text(max_size=80))
def test_fuzz_settings_text(text):
    path = TMP / "text.yaml"
    path.write_text(text)
    try:
        load_settings(path)
    except SettingsError as exc:
        assert "\n" not in str(exc)


GOOD_SCENARIO = {"name": "t", "arena": {"length_m": 5.0, "width_m": 3.0},
                 "start": {"x_m": 0.45, "y_m": 0.0, "yaw_deg": 0.0},
                 "goal": {"green": [[0.05, 0.30], [0.05, -0.30]]},
                 "balls": [{"color": "blue", "x_m": 3.2, "y_m": 0.6}], "seed": 7}


@FUZZ
@given(st.one_of(_overlay_of(GOOD_SCENARIO), values))
def test_fuzz_scenarios(change):
    data = dict(GOOD_SCENARIO, **change) if isinstance(change, dict) else change
    try:
        parse(data, "fuzz.yaml")
    except ScenarioError as exc:
        assert "\n" not in str(exc)


_ROOT: list = []


@FUZZ
@given(st.one_of(st.text(max_size=60), values.map(lambda v: __import__("json").dumps(v)),
                 st.dictionaries(st.sampled_from(["Mission", "Run", "Stop", "x"]),
                                 st.sampled_from(["SUCCESS", "FAILURE", "RUNNING",
                                                  "INVALID", "MAYBE", 3, None]),
                                 max_size=4).map(lambda d: __import__("json").dumps(d))))
def test_fuzz_tree_status_files(text):
    if not _ROOT:
        _ROOT.append(create_mission_tree(_settings()))
    path = TMP / "tree.json"
    path.write_text(text)
    try:
        load_statuses(_ROOT[0], path)
    except SettingsError as exc:
        assert str(path) in str(exc) and "\n" not in str(exc)


def _settings() -> Settings:
    _fmap()
    return _SETTINGS[0]


dtypes = st.sampled_from([np.uint8, np.uint16, np.float32, np.float64, np.int32])
sizes = st.integers(0, 24)


@st.composite
def frames(draw) -> Frame:
    w, h = draw(sizes), draw(sizes)
    fx = draw(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.just(20.0)))
    intr = Intrinsics(w, h, fx, draw(st.sampled_from([20.0, float("nan"), 0.0])),
                      w / 2, h / 2)
    cshape = draw(st.sampled_from([(h, w, 3), (h, w), (h, w, 4), (w, h, 3), (0, 0, 3)]))
    dshape = draw(st.sampled_from([(h, w), (h, w, 1), (w, h), (0,)]))
    color = draw(st.sampled_from(["noise", "blue", "zeros"]))
    rng = np.random.default_rng(draw(st.integers(0, 2**16)))
    c = rng.integers(0, 256, cshape).astype(draw(dtypes)) if color == "noise" else \
        np.zeros(cshape, dtype=draw(dtypes))
    if color == "blue" and c.ndim == 3 and c.shape[2] == 3:
        c[..., 0] = 230
    depth_kind = draw(st.sampled_from(["valid", "invalid", "nan", "huge"]))
    d = np.zeros(dshape, dtype=draw(dtypes))
    if depth_kind == "valid":
        d = (rng.integers(0, 6000, dshape)).astype(d.dtype)
    elif depth_kind == "nan" and d.dtype.kind == "f":
        d[...] = np.nan
    elif depth_kind == "huge":
        d = np.full(dshape, 65535).astype(d.dtype)
    scale = draw(st.sampled_from([0.001, 0.0, float("nan"), -1.0]))
    return Frame(c, d, intr, scale, 0.0, 0)


@FUZZ
@given(frames())
def test_fuzz_frames_through_the_detector(frame):
    det = Detector(_settings().detector, _settings().camera)
    try:
        obs = det.detect(frame)
    except BadFrame as exc:
        assert "\n" not in str(exc)
        return
    assert isinstance(obs, Observation)
    for b in (*obs.blue, *obs.red, *obs.green):
        assert math.isfinite(b.x) and math.isfinite(b.y)


@pytest.mark.parametrize("kind", ["empty", "all invalid"])
def test_empty_and_all_invalid_depth(settings, kind):
    """A real-size frame with blue everywhere but no usable depth: no ball, no error."""
    cam = settings.camera
    color = np.zeros((cam.height, cam.width, 3), np.uint8)
    color[200:260, 600:660] = (230, 80, 20)
    depth = np.zeros((cam.height, cam.width), np.uint16)
    frame = Frame(color, depth, cam.intrinsics, cam.depth_scale_m, 0.0, 0)
    if kind == "empty":
        frame = Frame(color[:0], depth[:0], Intrinsics(cam.width, 0, 927, 927, 640, 0),
                      0.001, 0.0, 0)
        with pytest.raises(BadFrame):
            Detector(settings.detector, cam).detect(frame)
        return
    assert Detector(settings.detector, cam).detect(frame).counts() == (0, 0, 0)
