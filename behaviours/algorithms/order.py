"""The planner: a time-cost model of a route, the exact best visiting order, rough angles.

A route starts at the start pose, stops at blue balls, returns to the start and turns to
face the basket. Its cost in seconds (the 2019 model, made exact; its weights in config
follow this robot as the behaviours drive it now):

- every straight leg at ``straight_speed_mps``;
- every turn at ``turn_rate_deg_s``: at the start, at each stop, at home to face the basket;
- for each red ball within ``red_safe_range_m`` of a leg, one dodge: the robot shifts
  sideways until the ball is at the safe range, on two diagonals of half-length
  ``dodge_half_length_m`` at ``dodge_speed_mps`` (their extra time over the straight they
  replace), plus ``dodge_switches`` × ``dodge_switch_s`` and ``dodge_overhead_s``.

Changes to the 2019 model, and why:
- a blue ball within ``pickup_halfwidth_m`` of a leg between stops is collected on the
  way (the roller eats what it drives over), so that order costs no extra stop or turn,
  instead of being thrown out. The leg home does not count: the robot homes on the basket
  there, not on balls;
- the dodge's extra distance is computed from how far the ball is from the leg, not a
  fixed penalty, so a ball that barely grazes a leg costs less than one on it;
- a leg whose straight way the red balls block is driven as a route around them
  (behaviours.algorithms.routes): given ``routed`` (the mission's), such a leg costs its
  route's length at ``route_speed_mps`` instead of dodges, so the order and the driving
  agree.

The exact search is brute force over every order for small N and a dynamic program over
(collected set, last stop, previous stop) for larger N: the previous stop is what the turn
at the last stop needs. Both share :class:`CostModel`, so they agree on every input.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Literal, cast, get_args

import numpy as np

from corral.perception.geometry import Point, bearing, distance, segment_offset, wrap
from corral.perception.observation import Observation

Mode = Literal["optimal", "occluded", "greedy"]
PlannerMode = Literal["optimal", "greedy"]  # the modes a user may ask for


def planner_mode(name: str) -> PlannerMode:
    """``name`` as a planner mode a user may ask for; ValueError for any other."""
    if name not in get_args(PlannerMode):
        raise ValueError(f"expected a planner mode (optimal or greedy), got {name!r}")
    return cast(PlannerMode, name)  # checked against the Literal's values just above


@dataclass(frozen=True)
class PlannerSettings:
    """Weights of the cost model and rules of the plan (config key ``planner``)."""

    mode: PlannerMode
    expected_blue: int = field(metadata={"range": (1, 12)})
    straight_speed_mps: float = field(metadata={"range": (0.01, 5.0)})
    turn_rate_deg_s: float = field(metadata={"range": (0.1, 720.0)})
    dodge_speed_mps: float = field(metadata={"range": (0.01, 5.0)})
    dodge_half_length_m: float = field(metadata={"range": (0.01, 2.0)})
    dodge_switches: int = field(metadata={"range": (0, 10)})
    dodge_switch_s: float = field(metadata={"range": (0.0, 10.0)})
    dodge_overhead_s: float = field(metadata={"range": (0.0, 30.0)})
    red_safe_range_m: float = field(metadata={"range": (0.0, 2.0)})
    route_speed_mps: float = field(metadata={"range": (0.01, 5.0)})
    pickup_halfwidth_m: float = field(metadata={"range": (0.0, 0.5)})
    small_angle_deg: float = field(metadata={"range": (0.0, 45.0)})
    first_nudge_deg: float = field(metadata={"range": (0.0, 45.0)})
    hidden_gap_m: float = field(metadata={"range": (0.0, 5.0)})
    brute_force_max: int = field(metadata={"range": (0, 8)})


@dataclass(frozen=True)
class Plan:
    """The route to drive.

    ``order`` indexes the survey's blue list (-1: the hidden ball); ``angles`` are the rough
    turns in radians (counter-clockwise +) at the start, at each stop, the last one toward home;
    ``unseen`` balls are left to search for.
    """

    mode: Mode
    order: tuple[int, ...]
    targets: tuple[Point, ...]
    angles: tuple[float, ...]
    cost_s: float
    dodges: int
    unseen: int = 0
    collected_by: tuple[int, ...] = ()

    def balls_after(self, stage: int) -> int:
        """How many balls are in once stage ``stage`` is done.

        Balls taken in once stage ``stage`` is done: balls on the way count too, and each
        unseen ball, searched for after the plan, is one more.
        """
        if stage < len(self.collected_by):
            return self.collected_by[stage]
        last = self.collected_by[-1] if self.collected_by else 0
        return last + stage - len(self.collected_by) + 1

    @property
    def stages(self) -> int:
        """How many stages the plan has (one per stop)."""
        return len(self.order) + self.unseen


Routed = Callable[[Point, Point, list[Point]], "float | None"]
"""The length of the route a leg a→b needs around the red balls, m; None: straight is clear."""


class CostModel:
    """Leg costs, headings and on-the-way pick-ups between the start (node N) and N balls."""

    def __init__(self, blue: list[Point], red: list[Point], planner: PlannerSettings,
                 start: Point = (0.0, 0.0), yaw0: float = 0.0,
                 routed: Routed | None = None) -> None:
        self.planner = planner
        self.n = n = len(blue)
        self.pts = pts = [*blue, start]
        self.yaw0, self.yaw_final = yaw0, wrap(yaw0 + math.pi)
        self.omega = math.radians(planner.turn_rate_deg_s)
        self.leg = np.zeros((n + 1, n + 1))
        self.dodges = np.zeros((n + 1, n + 1), dtype=int)
        self.head = np.zeros((n + 1, n + 1))
        self.onway = np.zeros((n + 1, n + 1), dtype=np.int64)
        self.routes: dict[tuple[int, int], float] = {}  # the routed legs' lengths, m
        for a, b in sorted(itertools.permutations(range(n + 1), 2), key=lambda ab: ab[0] > ab[1]):
            self.head[a, b] = bearing(pts[a], pts[b])
            length = None if routed is None or a > b else routed(pts[a], pts[b], red)
            if a > b and routed is not None:
                length = self.routes.get((b, a))
            cost, dodges = distance(pts[a], pts[b]) / planner.straight_speed_mps, 0
            if length is not None:
                self.routes[a, b] = length
                cost = length / planner.route_speed_mps
            for r in red if length is None else ():
                extra = self.dodge_cost(r, pts[a], pts[b])
                if extra is not None:
                    cost, dodges = cost + extra, dodges + 1
            self.leg[a, b], self.dodges[a, b] = cost, dodges
            for m in range(n):
                if m not in (a, b):
                    t, off = segment_offset(pts[m], pts[a], pts[b])
                    if 0.0 < t < 1.0 and abs(off) <= planner.pickup_halfwidth_m:
                        self.onway[a, b] |= 1 << m

    def dodge_cost(self, red: Point, a: Point, b: Point) -> float | None:
        """Extra seconds of one dodge around ``red`` on leg a→b, None when no dodge is needed."""
        planner = self.planner
        off = abs(segment_offset(red, a, b)[1])
        if off >= planner.red_safe_range_m:
            return None
        shift, half = planner.red_safe_range_m - off, planner.dodge_half_length_m
        diagonal = 2 * math.hypot(half, shift) / planner.dodge_speed_mps
        return (diagonal - 2 * half / planner.straight_speed_mps
                + planner.dodge_switches * planner.dodge_switch_s + planner.dodge_overhead_s)

    def turn(self, h_in: float, h_out: float) -> float:
        """Seconds to turn from heading ``h_in`` to ``h_out``."""
        return abs(wrap(h_out - h_in)) / self.omega

    def collected_by(self, stops: list[int]) -> tuple[int, ...]:
        """Cumulative balls taken in at each stop, those on the way included."""
        out, got, cur = [], 0, self.n
        for k in stops:
            got |= int(self.onway[cur, k]) | 1 << k
            out.append(bin(got).count("1"))
            cur = k
        return tuple(out)

    def route(self, stops: list[int]) -> tuple[float, int, int]:
        """(cost, dodges, collected mask) of driving ``stops`` then home.

        The same sums, in the same order, as the dynamic program.
        """
        home, cur, h, cost, dodges, got = self.n, self.n, self.yaw0, 0.0, 0, 0
        for k in [*stops, home]:
            cost = cost + self.turn(h, self.head[cur, k])
            cost = cost + self.leg[cur, k]
            dodges += int(self.dodges[cur, k])
            if k < home:
                got |= int(self.onway[cur, k]) | 1 << k
            h, cur = self.head[cur, k], k
        return float(cost + self.turn(h, self.yaw_final)), dodges, got

    @property
    def full(self) -> int:
        """The bit mask with every blue ball collected."""
        return (1 << self.n) - 1


def brute_force(model: CostModel) -> tuple[float, list[int]]:
    """The cheapest stop sequence, by trying every order.

    Cheapest stop sequence by trying every order; a ball already collected on the way is
    skipped.
    """
    best: tuple[float, list[int]] = (math.inf, [])
    for perm in itertools.permutations(range(model.n)):
        stops: list[int] = []
        got = 0
        for k in perm:
            cur = stops[-1] if stops else model.n
            if not got >> k & 1:
                got |= int(model.onway[cur, k]) | 1 << k
                stops.append(k)
        best = min(best, (model.route(stops)[0], stops))
    return best


def dynamic_program(model: CostModel) -> tuple[float, list[int]]:
    """The cheapest stop sequence, by a dynamic program over collected sets.

    Cheapest stop sequence by a DP over (collected mask, last stop j, previous stop i),
    vectorised over all masks with the same number of balls.
    """
    n, home = model.n, model.n
    if n == 0:
        return model.route([])[0], []
    size = 1 << n
    inf = math.inf
    value = np.full((size, n, n + 1), inf)
    heads = model.head
    # turn[i, j, k]: at stop j, arriving from i and leaving for k
    turn = np.abs((heads[None, :n, :] - heads[:, :n, None] + math.pi) % (2 * math.pi) - math.pi)
    turn = turn / model.omega
    for j in range(n):
        first = model.turn(model.yaw0, heads[home, j]) + model.leg[home, j]
        mask = (1 << j) | int(model.onway[home, j])
        value[mask, j, home] = min(value[mask, j, home], first)
    masks = np.arange(size)
    pop = np.array([bin(m).count("1") for m in range(size)])
    bits = 1 << np.arange(n)
    onway = model.onway[:n, :n]
    leg = model.leg[:n, :n]
    turn_t = turn.transpose(1, 0, 2)[:, :, :n]  # [j, i, k]
    for c in range(1, n):
        layer = masks[pop == c]
        # only (mask, j) pairs with j in mask can hold a value: gather those rows alone
        mi, jj = np.nonzero((layer[:, None] & bits[None, :]) != 0)
        src, here = layer[mi], value[layer[mi], jj]  # here: [pair, i]
        for k in range(n):
            free = (src & bits[k]) == 0
            cand = np.min(here[free] + turn_t[jj[free], :, k], axis=1) + leg[jj[free], k]
            target = src[free] | bits[k] | onway[jj[free], k]
            np.minimum.at(value, (target, k, jj[free]), cand)
    # close: every ball collected, go home from (j, i)
    final = value[model.full] + turn[:, :, home].T + model.leg[:n, home][:, None]
    final = final + np.array([model.turn(heads[j, home], model.yaw_final) for j in range(n)])[
        :, None]
    j, i = (int(k) for k in np.unravel_index(int(np.argmin(final)), final.shape))
    return float(final[j, i]), _backtrack(model, value, turn, model.full, j, i)


def _backtrack(model: CostModel, value: np.ndarray, turn: np.ndarray, mask: int, j: int,
               i: int) -> list[int]:
    """Recover the stops of state (mask, j, i) by finding, step by step, the state it came from."""
    n, home = model.n, model.n
    stops = [j]
    while i != home:
        target = value[mask, j, i]
        prev_mask = next(
            m for m in range(1 << n)
            if (m >> i & 1) and not (m >> j & 1)
            and (m | 1 << j | int(model.onway[i, j])) == mask
            and np.any(np.isclose(value[m, i, :] + turn[:, i, j] + model.leg[i, j], target,
                                  rtol=1e-12, atol=1e-9))
        )
        row = value[prev_mask, i, :] + turn[:, i, j] + model.leg[i, j]
        h = int(np.argmin(np.abs(row - target)))
        stops.append(i)
        mask, j, i = prev_mask, i, h
    return stops[::-1]


def best_order(model: CostModel) -> list[int]:
    """Brute force where it is cheap, the dynamic program beyond."""
    if model.n <= model.planner.brute_force_max:
        return brute_force(model)[1]
    return dynamic_program(model)[1]


def greedy_order(model: CostModel) -> list[int]:
    """The baseline: always the nearest ball not yet collected."""
    stops: list[int] = []
    got, cur = 0, model.n
    while got != model.full:
        k = min((k for k in range(model.n) if not got >> k & 1),
                key=lambda k: distance(model.pts[cur], model.pts[k]))
        got |= int(model.onway[cur, k]) | 1 << k
        stops.append(k)
        cur = k
    return stops


def rough_angles(model: CostModel, stops: list[int], others: list[Point]) -> tuple[float, ...]:
    """The turn at the start, at each stop and toward home, rad.

    The turn at the start, at each stop and toward home; small ones become 0, and the first
    is nudged away from the blue ball nearest in bearing to the first target, so the tracker
    locks onto the right one.
    """
    planner = model.planner
    small = math.radians(planner.small_angle_deg)
    angles, h, cur = [], model.yaw0, model.n
    for k in [*stops, model.n]:
        a = wrap(model.head[cur, k] - h)
        angles.append(0.0 if abs(a) < small else a)
        h, cur = model.head[cur, k], k
    if stops and others and planner.first_nudge_deg > 0:
        start, target = model.pts[model.n], model.pts[stops[0]]
        aim = bearing(start, target)
        side = min((wrap(bearing(start, p) - aim) for p in others if p != target), key=abs,
                   default=None)
        if side is not None:
            angles[0] -= math.copysign(math.radians(planner.first_nudge_deg), side)
    return tuple(angles)


def make_plan(obs: Observation, planner: PlannerSettings, routed: Routed | None = None) -> Plan:
    """Plan from a survey taken at the start pose (robot frame: start at origin, facing +x).

    ``routed``: the route lengths of legs the red balls block (see :class:`CostModel`).
    """
    blue = [b.xy for b in obs.blue]
    red = [b.xy for b in obs.red]
    hidden = obs.blue_hidden_behind
    if planner.mode == "optimal" and hidden is not None and len(blue) + 1 >= planner.expected_blue:
        mode: Mode = "occluded"
        front = blue[hidden]
        reach = math.hypot(*front)
        behind = (front[0] * (reach + planner.hidden_gap_m) / reach,
                  front[1] * (reach + planner.hidden_gap_m) / reach)
        points, index = [*blue, behind], [*range(len(blue)), -1]
        model = CostModel(points, red, planner, routed=routed)
        rest = [k for k in range(len(blue)) if k != hidden]
        stops = min(([hidden, len(blue), *p] for p in itertools.permutations(rest)),
                    key=lambda st: model.route(st)[0])
    else:
        full = len(blue) >= planner.expected_blue
        mode = "optimal" if planner.mode == "optimal" and full else "greedy"
        points, index = blue, list(range(len(blue)))
        model = CostModel(points, red, planner, routed=routed)
        stops = best_order(model) if mode == "optimal" else greedy_order(model)
    cost, dodges, got = model.route(stops)
    others = list(points)  # the tracker could mistake another blue ball for the target
    return Plan(mode=mode, order=tuple(index[k] for k in stops),
                targets=tuple(points[k] for k in stops),
                angles=rough_angles(model, stops, others), cost_s=cost, dodges=dodges,
                unseen=max(0, planner.expected_blue - bin(got).count("1")),
                collected_by=model.collected_by(stops))
