"""Confirm: a ball is reported once it has been matched in ``frames`` frames.

A match is a sighting near where the robot's own motion says a known ball should be. The
frames need not be consecutive: a track survives ``keep_missed`` missed frames, so with the
defaults (2 and 1) seen, missed, seen confirms a ball, and a confirmed ball stays through
one missed frame.

Real detectors flicker: a reflection, a speck or a sleeve makes a blob for one frame, and a
ball in glare is missed for one. A single-frame blob of the wrong colour in the path would
start a dodge, or steer the approach to the basket; this filter is what stands between one
frame's detections and the mission's decisions.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from corral.perception.geometry import Pose2
from corral.perception.observation import COLORS, Ball, Observation


@dataclass(frozen=True)
class ConfirmSettings:
    """Config key ``confirm``."""

    frames: int = field(metadata={"range": (1, 10)})
    keep_missed: int = field(metadata={"range": (0, 10)})
    match_m: float = field(metadata={"range": (0.01, 2.0)})
    match_per_m: float = field(metadata={"range": (0.0, 1.0)})


@dataclass
class Track:
    """One ball followed over frames: its last sighting, hits and misses in a row."""
    ball: Ball
    hits: int = 1
    misses: int = 0


class Confirmer:
    """The tracks of each colour, updated frame by frame."""
    def __init__(self, settings: ConfirmSettings) -> None:
        self.settings = settings
        self.tracks: dict[str, list[Track]] = {c: [] for c in COLORS}

    def update(self, obs: Observation, moved: tuple[float, float, float]) -> Observation:
        """The confirmed balls after a new frame ``obs`` and the robot's motion since the last.

        The confirmed balls after a new frame ``obs``; ``moved`` is the robot's motion
        since the last frame (forward m, left m, turn rad).
        """
        motion = Pose2(*moved)
        out: dict[str, list[Ball]] = {}
        hidden_ball = obs.blue[obs.blue_hidden_behind] if obs.blue_hidden_behind is not None \
            else None
        for colour in COLORS:
            tracks = []
            for t in self.tracks[colour]:  # where the motion puts what was seen
                x, y = motion.relative(t.ball.xy)
                ball = dataclasses.replace(t.ball, x=x, y=y)
                tracks.append(Track(ball, t.hits, t.misses + 1))
            free = list(tracks)
            for b in getattr(obs, colour):
                gate = self.settings.match_m + self.settings.match_per_m * b.range
                near = min(free, key=lambda t: math.dist(t.ball.xy, b.xy), default=None)
                if near is not None and math.dist(near.ball.xy, b.xy) <= gate:
                    free.remove(near)
                    near.ball, near.hits, near.misses = b, near.hits + 1, 0
                else:
                    tracks.append(Track(b, 1, 0))
            self.tracks[colour] = [t for t in tracks if t.misses <= self.settings.keep_missed]
            out[colour] = sorted((t.ball for t in self.tracks[colour]
                                  if t.hits >= self.settings.frames), key=lambda b: b.range)
        hidden = next((i for i, b in enumerate(out["blue"]) if b is hidden_ball), None)
        return dataclasses.replace(obs, blue=tuple(out["blue"]), red=tuple(out["red"]),
                                   green=tuple(out["green"]), blue_hidden_behind=hidden)
