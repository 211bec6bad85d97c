"""Survey: one Observation averaged over several consistent frames, for planning.

As the 2019 ``cor_init`` did, the robot looks for a while before it moves. Frames whose
ball counts disagree with the others are not mixed in: only the largest group of frames
with the same counts is averaged, ball by ball, matched to the group's first frame.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field

from corral.perception.observation import Ball, Observation


@dataclass(frozen=True)
class SurveySettings:
    """How long to look before planning (config key ``survey``)."""

    frames: int = field(metadata={"range": (1, 300)})
    max_frames: int = field(metadata={"range": (1, 1000)})
    match_radius_m: float = field(metadata={"range": (0.01, 2.0)})


def _average(first: tuple[Ball, ...], group: Sequence[tuple[Ball, ...]], radius: float
             ) -> tuple[Ball, ...] | None:
    out = []
    for ref in first:
        near = [min(balls, key=lambda b: math.dist(b.xy, ref.xy)) for balls in group]
        if any(math.dist(b.xy, ref.xy) > radius for b in near):
            return None  # the same counts, but not the same balls
        n = len(near)
        out.append(Ball(sum(b.x for b in near) / n, sum(b.y for b in near) / n,
                        sum(b.range for b in near) / n, sum(b.radius_px for b in near) / n))
    return tuple(out)


def survey(observations: Sequence[Observation], settings: SurveySettings) -> Observation | None:
    """The averaged Observation once ``s.frames`` consistent frames exist, else None."""
    if not observations:
        return None
    keyed = [((o.counts(), o.blue_hidden_behind is not None), o) for o in observations]
    best, n = Counter(k for k, _ in keyed).most_common(1)[0]
    if n < settings.frames:
        return None
    group = [o for k, o in keyed if k == best][-settings.frames:]
    ref = group[0]
    colours = {}
    for name in ("blue", "red", "green"):
        avg = _average(getattr(ref, name), [getattr(o, name) for o in group],
                       settings.match_radius_m)
        if avg is None:
            return None
        colours[name] = avg
    return Observation(stamp=group[-1].stamp, blue_hidden_behind=ref.blue_hidden_behind,
                       frame=group[-1].frame, floor=group[-1].floor,
                       received=group[-1].received, **colours)
