"""The myRIO frame codec: layout, index map, signs, clamping and refusal of non-finite values."""

from __future__ import annotations

import dataclasses
import logging
import math
import struct

import pytest
from hypothesis import given
from hypothesis import strategies as st

from corral.transport.codec import FRAME_BYTES, STOP, MotionCommand, decode, encode, raw_values

unit = st.floats(min_value=-1.0, max_value=1.0, allow_nan=False, width=32)


@given(unit, unit, unit, unit, unit)
def test_round_trip_in_range(settings, f, left, t, r, lift):
    cmd = MotionCommand(f, left, t, r, lift)
    assert decode(encode(cmd, settings.myrio.frame), settings.myrio.frame) == cmd


def test_frame_is_96_little_endian_float32(settings):
    data = encode(MotionCommand(forward=0.5), settings.myrio.frame)
    assert len(data) == FRAME_BYTES == 96
    assert struct.unpack("<24f", data)[1] == 0.5


def test_2019_index_map_and_signs(settings):
    cmd = MotionCommand(forward=0.5, left=0.25, turn=0.125, roller=1.0, lift=1.0)
    values = raw_values(encode(cmd, settings.myrio.frame))
    assert values[1] == 0.5            # forward
    assert values[0] == -0.25          # lateral, + right on the myRIO
    assert values[4] == -0.125         # rotation, + clockwise on the myRIO
    assert values[14] == 1.0 and values[17] == 1.0
    others = [v for i, v in enumerate(values) if i not in (0, 1, 4, 14, 17)]
    assert others == [0.0] * 19


def test_index_map_is_configuration(settings):
    fmap = dataclasses.replace(settings.myrio.frame, forward_index=7, left_sign=1)
    values = raw_values(encode(MotionCommand(forward=0.3, left=0.5), fmap))
    assert values[7] == pytest.approx(0.3) and values[1] == 0.0 and values[0] == 0.5


def test_duplicate_indices_refused(settings):
    with pytest.raises(ValueError, match="different indices"):
        dataclasses.replace(settings.myrio.frame, turn_index=1)


def test_out_of_range_is_clamped(settings):
    cmd = MotionCommand(forward=3.0, left=-7.0, turn=1.5)
    assert decode(encode(cmd, settings.myrio.frame), settings.myrio.frame) == MotionCommand(
        forward=1.0, left=-1.0, turn=1.0)


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_becomes_stop_and_logs(settings, caplog, bad):
    with caplog.at_level(logging.ERROR, logger="transport.codec"):
        data = encode(MotionCommand(forward=0.4, turn=bad), settings.myrio.frame)
    assert data == encode(STOP, settings.myrio.frame)
    assert "non-finite" in caplog.text


def test_decode_refuses_wrong_length_and_nan(settings):
    with pytest.raises(ValueError, match="96 bytes"):
        decode(b"\0" * 95, settings.myrio.frame)
    nan_frame = struct.pack("<24f", *([math.nan] * 24))
    assert decode(nan_frame, settings.myrio.frame) == STOP
