"""The oracle lower bound of an arena: the time of a robot that knows everything and needs no
perception. It drives the shortest legal route at full speed: the start, every blue ball
(reached facing it, since the roller is at the front), then the basket, with each turn at
the full turn rate and the release itself. Red balls are passed on the shortest path
around a disc the body cannot enter. Ignoring acceleration makes it a true lower bound."""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

from perception.geometry import Point, wrap
from sim.config import SimSettings
from sim.scenario import BALL_RADIUS_M, Scenario


def around(a: Point, b: Point, centre: Point, radius: float) -> float:
    """Length of the shortest path from a to b that stays out of a disc."""
    ax, ay = a[0] - centre[0], a[1] - centre[1]
    bx, by = b[0] - centre[0], b[1] - centre[1]
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, -(ax * dx + ay * dy) / length2))
    if math.hypot(ax + t * dx, ay + t * dy) >= radius:
        return math.sqrt(length2)
    ra, rb = math.hypot(ax, ay), math.hypot(bx, by)
    if ra <= radius or rb <= radius:  # an end inside the disc: no legal way, count straight
        return math.sqrt(length2)
    angle = abs(wrap(math.atan2(by, bx) - math.atan2(ay, ax)))
    arc = angle - math.acos(radius / ra) - math.acos(radius / rb)
    return math.sqrt(ra * ra - radius * radius) + math.sqrt(rb * rb - radius * radius) + \
        radius * max(0.0, arc)


def leg_length(a: Point, b: Point, reds: Sequence[Point], clearance: float) -> float:
    extra = sum(around(a, b, r, clearance) - math.dist(a, b) for r in reds)
    return math.dist(a, b) + extra


def lower_bound(sc: Scenario, s: SimSettings, release_s: float) -> float:
    """Seconds: the best order of the blue balls, then home to the basket and release."""
    v, omega = s.forward_full_mps, math.radians(s.turn_full_deg_s)
    blue = [(b.x, b.y) for b in sc.balls if b.color == "blue"]
    reds = [(b.x, b.y) for b in sc.balls if b.color == "red"]
    clearance = s.body_width_m / 2 + BALL_RADIUS_M
    (gx1, gy1), (gx2, gy2) = sc.green
    # where the centre stands when the mouth is in the basket, facing it
    home = ((gx1 + gx2) / 2 + s.release_zone_m / 2 + s.body_length_m / 2 - s.mouth_depth_m / 2,
            (gy1 + gy2) / 2)
    basket_heading = math.atan2(((gy1 + gy2) / 2) - home[1], ((gx1 + gx2) / 2) - home[0])
    best = math.inf
    for order in itertools.permutations(blue):
        pts = [sc.start[:2], *order, home]
        heading, total = sc.start[2], 0.0
        for a, b in itertools.pairwise(pts):
            leg = math.atan2(b[1] - a[1], b[0] - a[0])
            total += abs(wrap(leg - heading)) / omega + leg_length(a, b, reds, clearance) / v
            heading = leg
        total += abs(wrap(basket_heading - heading)) / omega
        best = min(best, total)
    return best + release_s
