"""MotionCommand and the myRIO frame codec: 24 little-endian float32 values, 96 bytes.

The robot frame is REP 103 (forward, left, counter-clockwise); the myRIO's own conventions
(lateral right, clockwise) live only in the configured index map and signs.
"""

from __future__ import annotations

import functools
import logging
import math
import socket
import struct
from dataclasses import dataclass, field

FRAME_VALUES = 24
FRAME_BYTES = FRAME_VALUES * 4
_STRUCT = struct.Struct(f"<{FRAME_VALUES}f")  # little-endian float32
log = logging.getLogger(__name__)


@dataclass(frozen=True)
class MotionCommand:
    """What the robot should do now, each value in [-1, 1] of full scale.

    forward/left/turn are body velocities (turn counter-clockwise positive); roller is 1
    while reversing it to release; lift is 1 with the pick-up module up.
    """

    forward: float = 0.0
    left: float = 0.0
    turn: float = 0.0
    roller: float = 0.0
    lift: float = 0.0

    def values(self) -> tuple[float, float, float, float, float]:
        """(forward, left, turn, roller, lift)."""
        return (self.forward, self.left, self.turn, self.roller, self.lift)


STOP = MotionCommand()
CHANNELS = ("forward", "left", "turn", "roller", "lift")


@dataclass(frozen=True)
class FrameMap:
    """Where each MotionCommand channel goes in the 24-value frame, and with what sign."""

    forward_index: int = field(metadata={"range": (0, FRAME_VALUES - 1)})
    left_index: int = field(metadata={"range": (0, FRAME_VALUES - 1)})
    turn_index: int = field(metadata={"range": (0, FRAME_VALUES - 1)})
    roller_index: int = field(metadata={"range": (0, FRAME_VALUES - 1)})
    lift_index: int = field(metadata={"range": (0, FRAME_VALUES - 1)})
    forward_sign: int = field(metadata={"choices": (-1, 1)})
    left_sign: int = field(metadata={"choices": (-1, 1)})
    turn_sign: int = field(metadata={"choices": (-1, 1)})
    roller_sign: int = field(metadata={"choices": (-1, 1)})
    lift_sign: int = field(metadata={"choices": (-1, 1)})

    def __post_init__(self) -> None:
        indices = [index for index, _ in self.slots()]
        if len(set(indices)) != len(indices):
            raise ValueError(f"expected five different indices, got {indices}")

    def slots(self) -> tuple[tuple[int, int], ...]:
        """(index, sign) of forward, left, turn, roller and lift, in that order."""
        return self._slots

    @functools.cached_property
    def _slots(self) -> tuple[tuple[int, int], ...]:
        """Derived once, on first use (cached in the instance, not a field)."""
        return tuple((getattr(self, f"{c}_index"), getattr(self, f"{c}_sign"))
                     for c in CHANNELS)


def _clamp(v: float) -> float:
    return max(-1.0, min(1.0, v))


def encode(cmd: MotionCommand, fmap: FrameMap) -> bytes:
    """MotionCommand → 96 bytes; clamps to [-1, 1] and sends STOP for any non-finite value."""
    values = cmd.values()
    if not all(math.isfinite(v) for v in values):
        log.error("refusing non-finite command %s; sending STOP", cmd)
        values = STOP.values()
    frame = [0.0] * FRAME_VALUES
    for (index, sign), v in zip(fmap.slots(), values, strict=True):
        frame[index] = sign * _clamp(v)
    return _STRUCT.pack(*frame)


def decode(data: bytes, fmap: FrameMap) -> MotionCommand:
    """96 bytes → MotionCommand; a non-finite value decodes as STOP, out-of-range is clamped."""
    if len(data) != FRAME_BYTES:
        raise ValueError(f"a myRIO frame is {FRAME_BYTES} bytes, got {len(data)}")
    frame = _STRUCT.unpack(data)
    values = [sign * frame[index] for index, sign in fmap.slots()]
    if not all(math.isfinite(v) for v in values):
        log.error("received a non-finite frame; treating it as STOP")
        return STOP
    return MotionCommand(*(_clamp(v) for v in values))


def raw_values(data: bytes) -> list[float]:
    """All 24 values of a frame, for logs and the bench stub."""
    return list(_STRUCT.unpack(data))


def recv_frame(sock: socket.socket) -> bytes | None:
    """Read exactly one frame from a connected socket; None when the peer closed."""
    buf = bytearray()
    while len(buf) < FRAME_BYTES:
        chunk = sock.recv(FRAME_BYTES - len(buf))
        if not chunk:
            return None
        buf += chunk
    return bytes(buf)
