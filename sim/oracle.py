"""The honest bound of an arena: a time no run in the simulated world can beat.

It is the time of a robot that knows everything, needs no perception and has no inertia,
driving at its fastest ground speed (forward and sideways at full scale at once, with this
run's drive gains) while it turns, which it does concurrently and so never costs time:
- a blue ball is taken in once the ball is inside the mouth, so the centre need come only
  within ``reach`` of it (the mouth's far corner), not onto it;
- the run ends on the first tick with the lift up and the roller reversed while the mouth
  is in the release zone, so the release costs nothing and the centre need come only
  within the mouth's offset of that zone;
- red balls are passed on the shortest path around a disc that the body cannot enter,
  counted only where the disc is clear of a leg's ends (so that freedom at the ends can
  never make the detour too long), and the largest detour of a leg, not their sum.
Every relaxation makes the bound smaller, never larger: its legs are lengths that any
legal path must have. Zero-mean slip is the one thing it does not bound.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

from corral.perception.geometry import Point, wrap
from corral.sim.config import SimSettings
from corral.sim.scenario import BALL_RADIUS_M, Scenario


@dataclass(frozen=True)
class Envelope:
    """What bounds a run: speed and the distances that a pick-up and a release leave."""

    speed_mps: float  # fastest ground speed, m/s
    reach_m: float  # the centre takes a ball in from this far, m
    mouth_ahead_m: float  # the mouth's middle ahead of the centre, m
    clearance_m: float  # nearer than this, the centre's body touches a red ball, m
    zone: tuple[float, float, float]  # release zone: mouth x at most, mouth y between, m


def envelope(scenario: Scenario, sim: SimSettings,
             gains: Sequence[float] = (1.0, 1.0, 1.0)) -> Envelope:
    """The honest bound for a scenario: a time no successful run can beat, s."""
    hl, hw = sim.body_length_m / 2, sim.body_width_m / 2
    (_, ya), (_, yb) = scenario.green
    return Envelope(speed_mps=math.hypot(sim.forward_full_mps * gains[0],
                                         sim.lateral_full_mps * gains[1]),
                    reach_m=math.hypot(hl, sim.mouth_width_m / 2),
                    mouth_ahead_m=hl - sim.mouth_depth_m / 2,
                    clearance_m=min(hl, hw) + BALL_RADIUS_M,
                    zone=(sim.release_zone_m, min(ya, yb), max(ya, yb)))


def kinematic_s(a: Sequence[float], b: Sequence[float], env: Envelope) -> float:
    """The least time the bound's robot needs to go from pose a to pose b (x, y, yaw), s.

    Its fastest ground speed over the translation; the turn, as in the bound, costs
    nothing. Summed over a stage's ticks: the stage's *bound's share* (``corral bench``), so
    a turn on the spot shows as seconds above it.
    """
    return math.dist(a[:2], b[:2]) / env.speed_mps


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


def leg_m(a: Point, slack_a: float, b: Point, slack_b: float, reds: Sequence[Point],
          clearance: float) -> float:
    """A lower bound on the legal path between points near a and near b, m.

    The shortest legal path between a point within ``slack_a`` of a and one within
    ``slack_b`` of b is at least this long.
    """
    straight = math.dist(a, b)
    detour = max((around(a, b, r, clearance) - straight for r in reds
                  if math.dist(r, a) > slack_a + clearance
                  and math.dist(r, b) > slack_b + clearance), default=0.0)
    return max(0.0, straight + detour - slack_a - slack_b)


def to_zone_m(p: Point, slack: float, env: Envelope) -> float:
    """The shortest way from within ``slack`` of p to where the mouth is in the zone, m.

    From within ``slack`` of p to where the centre can put the mouth in the zone (the
    zone grown by the mouth's offset, a box around every such place).
    """
    x_max, y_lo, y_hi = env.zone
    grow = env.mouth_ahead_m
    dx = max(0.0, p[0] - (x_max + grow))
    dy = max(0.0, y_lo - grow - p[1], p[1] - (y_hi + grow))
    return max(0.0, math.hypot(dx, dy) - slack)


def order_time(scenario: Scenario, env: Envelope, order: Sequence[int]) -> float:
    """Seconds to take the blue balls in this order (indices into the blue balls), then release."""
    blue = [(b.x, b.y) for b in scenario.balls if b.color == "blue"]
    reds = [(b.x, b.y) for b in scenario.balls if b.color == "red"]
    at, slack, metres = scenario.start[:2], 0.0, 0.0
    for i in order:
        metres += leg_m(at, slack, blue[i], env.reach_m, reds, env.clearance_m)
        at, slack = blue[i], env.reach_m
    metres += to_zone_m(at, slack, env)
    return metres / env.speed_mps


def honest_bound(scenario: Scenario, sim: SimSettings,
                 gains: Sequence[float] = (1.0, 1.0, 1.0)) -> float:
    """Seconds: the best order of the blue balls, then the release."""
    env = envelope(scenario, sim, gains)
    n = sum(b.color == "blue" for b in scenario.balls)
    return min(order_time(scenario, env, order) for order in itertools.permutations(range(n)))


def nearest_first(scenario: Scenario) -> tuple[int, ...]:
    """The greedy order: always the nearest blue ball not yet taken."""
    blue = [(b.x, b.y) for b in scenario.balls if b.color == "blue"]
    at, left, order = scenario.start[:2], set(range(len(blue))), []
    while left:
        i = min(left, key=lambda k: (math.dist(at, blue[k]), k))
        order.append(i)
        left.remove(i)
        at = blue[i]
    return tuple(order)
