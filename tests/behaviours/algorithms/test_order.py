"""The planner: exact search against brute force, the cost model's parts, angles and modes."""

from __future__ import annotations

import dataclasses
import math

import pytest
import yaml
from hypothesis import given
from hypothesis import settings as hsettings
from hypothesis import strategies as st

from corral.behaviours.algorithms.order import (
    CostModel,
    brute_force,
    dynamic_program,
    greedy_order,
    make_plan,
    rough_angles,
)
from corral.perception.observation import Ball, Observation
from tests.files import SCENARIOS


@pytest.fixture()
def ps(settings):
    return settings.planner


def _obs(blue, red=(), hidden=None):
    def balls(pts):
        return tuple(Ball(x, y, math.hypot(x, y), 10.0) for x, y in pts)
    return Observation(stamp=0.0, blue=balls(blue), red=balls(red), blue_hidden_behind=hidden)


point = st.tuples(st.floats(0.3, 4.5), st.floats(-1.5, 1.5))


@hsettings(max_examples=60, deadline=None)
@given(st.lists(point, min_size=0, max_size=7), st.lists(point, max_size=4))
def test_dynamic_program_equals_brute_force(settings, blue, red):
    model = CostModel(blue, red, settings.planner)
    bf_cost, _ = brute_force(model)
    dp_cost, dp_stops = dynamic_program(model)
    assert dp_cost == pytest.approx(bf_cost, rel=1e-9)
    cost, _, got = model.route(dp_stops)
    assert cost == pytest.approx(dp_cost, rel=1e-9)
    assert got == model.full


def test_dodge_penalty_is_added_per_red_ball_near_a_leg(ps):
    clear = CostModel([(2.0, 0.0)], [(1.0, 0.5)], ps).route([0])
    blocked = CostModel([(2.0, 0.0)], [(1.0, 0.1)], ps).route([0])
    assert clear[1] == 0 and blocked[1] == 2  # out and back: the red ball is by both legs
    shift = ps.red_safe_range_m - 0.1
    one = (2 * math.hypot(ps.dodge_half_length_m, shift) / ps.dodge_speed_mps
           - 2 * ps.dodge_half_length_m / ps.straight_speed_mps
           + ps.dodge_switches * ps.dodge_switch_s + ps.dodge_overhead_s)
    assert blocked[0] - clear[0] == pytest.approx(2 * one)


def test_plan_pays_distance_to_avoid_a_dodge(ps):
    # with cheap turns, the shortest tour S→A→C→B→S passes the red ball by leg A–C; the plan
    # drives the longer tour without a dodge, because the dodge (the 2019 robot's slow one)
    # costs more than the detour
    quick = dataclasses.replace(ps, turn_rate_deg_s=360.0, dodge_speed_mps=0.10,
                                dodge_switch_s=1.0, dodge_overhead_s=3.0)
    blue = [(2.0, 0.8), (2.0, -0.8), (3.5, 0.0)]
    red = [(2.75, 0.42)]
    model = CostModel(blue, red, quick)
    shortest = model.route([0, 2, 1])
    plan = make_plan(_obs(blue, red), quick)
    assert shortest[1] == 1 and plan.dodges == 0
    assert plan.order in ((0, 1, 2), (2, 1, 0))
    assert plan.cost_s < shortest[0]


def test_blue_ball_on_a_leg_is_picked_up_on_the_way(ps):
    blue = [(1.0, 0.0), (2.0, 0.02), (3.0, 0.05)]
    plan = make_plan(_obs(blue), ps)
    assert plan.mode == "optimal" and plan.order == (2,) and plan.unseen == 0
    model = CostModel(blue, [], ps)
    assert model.route([2])[2] == model.full
    no_pickup = CostModel(blue, [], dataclasses.replace(ps, pickup_halfwidth_m=0.0))
    assert len(brute_force(no_pickup)[1]) == 3
    assert brute_force(model)[0] < brute_force(no_pickup)[0]


def test_small_angles_become_zero(ps):
    s = dataclasses.replace(ps, expected_blue=1, first_nudge_deg=0.0)
    ahead = make_plan(_obs([(3.0, 3.0 * math.tan(math.radians(3)))]), s)
    aside = make_plan(_obs([(3.0, 3.0 * math.tan(math.radians(10)))]), s)
    assert ahead.angles[0] == 0.0
    assert math.degrees(aside.angles[0]) == pytest.approx(10.0)
    # at the ball, the turn to face home is a half turn
    assert abs(math.degrees(aside.angles[1])) == pytest.approx(180.0)


def test_first_turn_is_nudged_away_from_the_neighbouring_blue_ball(ps):
    target = (2.0, 2.0 * math.tan(math.radians(20)))

    def first_turn(neighbour_deg):
        other = (4.0, 4.0 * math.tan(math.radians(neighbour_deg)))
        model = CostModel([target, other], [], ps)
        return math.degrees(rough_angles(model, [0, 1], [target, other])[0])
    assert first_turn(26) == pytest.approx(20.0 - ps.first_nudge_deg)  # neighbour on the left
    assert first_turn(14) == pytest.approx(20.0 + ps.first_nudge_deg)  # neighbour on the right


def test_occluded_takes_front_then_hidden_then_rest(ps):
    blue = [(2.0, 0.4), (3.0, -1.0)]
    plan = make_plan(_obs(blue, hidden=0), ps)
    assert plan.mode == "occluded"
    assert plan.order == (0, -1, 1)
    # the hidden ball lies straight behind the front one: go straight on
    assert plan.angles[1] == 0.0
    reach = math.hypot(2.0, 0.4)
    assert math.hypot(*plan.targets[1]) == pytest.approx(reach + ps.hidden_gap_m)


def test_greedy_when_balls_are_missing_or_asked_for(ps):
    two = make_plan(_obs([(3.0, 1.0), (2.0, -0.5)]), ps)
    assert two.mode == "greedy" and two.order == (1, 0) and two.unseen == 1
    three = [(3.0, 1.0), (2.0, -0.5), (4.0, 0.0)]
    asked = make_plan(_obs(three), dataclasses.replace(ps, mode="greedy"))
    assert asked.mode == "greedy" and asked.order == (1, 0, 2)


def test_2019_report_example_greedy_three_dodges_plan_one(ps):
    scenario = yaml.safe_load((SCENARIOS / "report2019.yaml").read_text())
    sx, sy = scenario["start"]["x_m"], scenario["start"]["y_m"]
    pts = {c: [(b["x_m"] - sx, b["y_m"] - sy) for b in scenario["balls"] if b["color"] == c]
           for c in ("blue", "red")}
    model = CostModel(pts["blue"], pts["red"], ps)
    greedy_cost, greedy_dodges, _ = model.route(greedy_order(model))
    plan = make_plan(_obs(pts["blue"], pts["red"]), ps)
    assert greedy_dodges == 3
    assert plan.mode == "optimal" and plan.dodges == 1
    assert plan.cost_s < greedy_cost


def test_twelve_balls_use_the_dynamic_program(ps):
    blue = [(0.5 + 0.35 * k, (-1) ** k * 0.1 * k) for k in range(12)]
    plan = make_plan(_obs(blue), dataclasses.replace(ps, expected_blue=12))
    model = CostModel(blue, [], ps)
    assert plan.cost_s == pytest.approx(dynamic_program(model)[0])
    assert model.route([b for b in plan.order])[2] == model.full


def test_a_leg_the_red_balls_block_costs_its_route_not_a_dodge(settings):
    """The order is costed on the legs as the mission drives them: a leg behind a red screen
    costs its route round the screen, the same either way; a clear leg its straight line."""
    from corral.behaviours.algorithms.routes import routed_length, survey_routes
    b, ps = settings.behaviours, settings.planner
    routed = survey_routes(b.arena, b.route, b.arena.start)
    screen = [(2.0, -0.6), (2.0, 0.0), (2.0, 0.6)]  # survey frame: 2.45 m along the arena
    blue = [(3.0, 0.0), (1.0, 1.0)]
    model = CostModel(blue, screen, ps, routed=routed)
    start = b.arena.start
    length = routed_length(start.apply((0.0, 0.0)), start.apply(blue[0]),
                           [start.apply(r) for r in screen], b.arena, b.route)
    assert length is not None and length > 3.0
    home = model.n
    assert model.leg[home, 0] == pytest.approx(length / ps.route_speed_mps, rel=0.02)  # either way
    assert model.leg[0, home] == model.leg[home, 0] and model.dodges[home, 0] == 0
    assert model.leg[home, 1] == pytest.approx(math.hypot(1.0, 1.0) / ps.straight_speed_mps)
    plain = CostModel(blue, screen, ps)
    assert plain.dodges[home, 0] > 0  # without routes: the reflexes' dodges
    plan = make_plan(_obs(blue, screen), ps, routed)
    assert plan.cost_s == pytest.approx(model.route(list(plan.order))[0])
