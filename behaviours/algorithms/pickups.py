"""What a pick-up leaves: where the ball was taken in, and whether the camera saw it go in."""

from __future__ import annotations

from dataclasses import dataclass

from corral.perception.geometry import Point


@dataclass(frozen=True)
class Held:
    """One ball believed held (``/mission/held``)."""

    place: Point  # where the mouth took it in, world frame, m
    sure: bool  # the camera saw it go in front of the mouth's middle (else: look again)
    at: float  # when, mission clock s
    ball: int | None = None  # the ball model's track of it (None: pushed without the model)
    looked: bool = False  # Check pick-up looked where it went in and saw no ball there
