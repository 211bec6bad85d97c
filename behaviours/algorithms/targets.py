"""What the robot heads for: the blue ball to line up with, or the basket's middle.

Pure functions of an Observation: TrackBlue lines up with :func:`pick_target`'s ball, and
the dodge and AvoidRed judge a red ball against the same target.
"""

from __future__ import annotations

import math

from corral.perception.geometry import Point
from corral.perception.observation import Ball, Observation


def pick_target(blues: tuple[Ball, ...], corridor_m: float) -> Ball | None:
    """The blue ball to line up with: the nearest in the corridor ahead, else the most central.

    The nearest blue ball in the corridor ahead: the roller meets it first, so it is the
    one to line up with (of two balls nearly in line, the nearer is not always the most central);
    without one, the ball nearest the image centre.
    """
    ahead = [b for b in blues if abs(b.y) <= corridor_m]
    if ahead:
        return min(ahead, key=lambda b: b.x)
    return min(blues, key=lambda b: abs(math.atan2(b.y, b.x)), default=None)


def target_point(obs: Observation | None, goal: bool, corridor_m: float) -> Point | None:
    """Where the robot is heading, robot frame: TrackBlue's target, or the green balls' middle."""
    if obs is None:
        return None
    if goal:
        if not obs.green:
            return None
        return (sum(b.x for b in obs.green) / len(obs.green),
                sum(b.y for b in obs.green) / len(obs.green))
    ball = pick_target(obs.blue, corridor_m)
    return None if ball is None else ball.xy


def target_bearing(obs: Observation | None, goal: bool, corridor_m: float) -> float | None:
    """The bearing of :func:`target_point`, rad, or None when it is not in view."""
    p = target_point(obs, goal, corridor_m)
    return None if p is None else math.atan2(p[1], p[0])
