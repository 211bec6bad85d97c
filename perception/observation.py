"""What the detector saw: balls in the robot frame, per colour."""

from __future__ import annotations

from dataclasses import dataclass, field

from corral.perception.floor import FloorEstimate

COLORS = ("blue", "red", "green")  # the ball colours, in the order of Observation's fields


@dataclass(frozen=True)
class Ball:
    """One detected ball: its centre in the robot frame, its range and its image radius.

    One detected ball: centre (x forward, y left) in metres in the robot frame,
    camera range to its centre in metres, and its image radius in pixels.
    """

    x: float
    y: float
    range: float
    radius_px: float

    @property
    def xy(self) -> tuple[float, float]:
        """The centre, robot frame (x forward, y left), m."""
        return (self.x, self.y)


@dataclass(frozen=True)
class Observation:
    """One frame's detections.

    ``blue_hidden_behind`` is the index in ``blue`` of a ball whose blob is too large for its
    depth: a second blue ball hides behind it, in line.
    """

    stamp: float
    blue: tuple[Ball, ...] = ()
    red: tuple[Ball, ...] = ()
    green: tuple[Ball, ...] = ()
    blue_hidden_behind: int | None = None
    frame: int = field(default=-1)
    floor: FloorEstimate | None = None  # the floor the balls were placed on
    received: float | None = None  # when it reached the controller (None: at ``stamp``), s

    @property
    def arrival(self) -> float:
        """When the controller got it: its age for the safety guard counts from here."""
        return self.stamp if self.received is None else self.received

    def counts(self) -> tuple[int, int, int]:
        """How many blue, red and green balls it holds."""
        return (len(self.blue), len(self.red), len(self.green))

    def summary(self) -> dict[str, object]:
        """Compact form for tick logs."""
        def pts(balls: tuple[Ball, ...]) -> list[list[float]]:
            return [[round(b.x, 3), round(b.y, 3)] for b in balls]
        return {"stamp": round(self.stamp, 4), "blue": pts(self.blue), "red": pts(self.red),
                "green": pts(self.green), "hidden": self.blue_hidden_behind,
                "floor": self.floor.summary() if self.floor is not None else None}
