"""Scenario files and the arena generator (sim/scenario.py): parsing, one-line errors, legality."""

from __future__ import annotations

import math

import pytest
import yaml

from corral.sim.scenario import (
    MIN_FROM_START_M,
    MIN_SPACING_M,
    ScenarioError,
    generate,
    load_scenario,
    parse,
)

GOOD = {
    "name": "t", "arena": {"length_m": 5.0, "width_m": 3.0},
    "start": {"x_m": 0.45, "y_m": 0.0, "yaw_deg": 0.0},
    "goal": {"green": [[0.05, 0.30], [0.05, -0.30]]},
    "balls": [{"color": "blue", "x_m": 3.2, "y_m": 0.6}, {"color": "red", "x_m": 2.9, "y_m": 0.1}],
    "seed": 7,
}


def _with(path: str, value):
    data = yaml.safe_load(yaml.safe_dump(GOOD))
    keys = path.split(".")
    node = data
    for k in keys[:-1]:
        node = node[int(k)] if k.isdigit() else node[k]
    last = keys[-1]
    if value is KeyError:
        del node[last]
    elif last.isdigit():
        node[int(last)] = value
    else:
        node[last] = value
    return data


def test_good_scenario_parses():
    sc = parse(GOOD, "t.yaml")
    assert sc.start == (0.45, 0.0, 0.0) and len(sc.balls) == 2 and sc.seed == 7


@pytest.mark.parametrize(("path", "value", "message"), [
    ("balls.0.x_m", 5.2, r"balls\[0\]: \(5\.2, 0\.6\) is outside the 5\.0 × 3\.0 m arena"),
    ("balls.1", {"color": "red", "x_m": 3.23, "y_m": 0.61}, r"balls\[0\] and balls\[1\] overlap"),
    ("balls.1.color", "purple", r"balls\[1\]\.color: expected blue or red, got 'purple'"),
    ("balls.1.color", "green", r"green balls belong in goal\.green"),
    ("goal.green", [[0.05, 0.3]], r"goal\.green: expected two green balls"),
    ("arena.depth_m", 1.0, r"arena\.depth_m: unknown key"),
    ("seed", KeyError, r"t\.yaml\.seed: missing"),
    ("start.x_m", "near", r"start\.x_m: expected a number, got 'near'"),
    ("start.y_m", 2.0, r"start: \(0\.45, 2\.0\) is outside the arena"),
    ("arena.width_m", -3, r"arena: expected a positive size"),
])
def test_broken_scenarios_give_one_line(path, value, message):
    with pytest.raises(ScenarioError, match=message) as info:
        parse(_with(path, value), "t.yaml")
    assert "\n" not in str(info.value)


def test_scenario_file_errors(tmp_path):
    with pytest.raises(ScenarioError, match=r"nope\.yaml: cannot read"):
        load_scenario(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    with pytest.raises(ScenarioError, match=r"bad\.yaml: invalid YAML at line"):
        load_scenario(bad)


def test_generator_is_legal_over_1000_seeds():
    for seed in range(1000):
        sc = generate(seed)
        assert [b.color for b in sc.balls].count("blue") == 3
        assert [b.color for b in sc.balls].count("red") == 3
        pts = [(b.x, b.y) for b in sc.balls]
        for i, p in enumerate(pts):
            assert MIN_SPACING_M <= p[0] <= sc.length - MIN_SPACING_M
            assert abs(p[1]) <= sc.width / 2 - MIN_SPACING_M
            assert math.dist(p, sc.start[:2]) >= MIN_FROM_START_M
            assert all(math.dist(p, q) >= MIN_SPACING_M for q in pts[i + 1:])
        assert parse(yaml.safe_load(sc.to_yaml()), "gen") == sc
    assert generate(5) == generate(5) and generate(5) != generate(6)
