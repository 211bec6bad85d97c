"""corral bench: its statistics, the oracle lower bound, and a small run end to end."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from sim.oracle import around, lower_bound
from sim.scenario import Scenario, ScenarioBall
from trees.bench import percentile, stats, wilson


@pytest.mark.parametrize(("k", "n", "lo", "hi"), [
    (0, 10, 0.0, 0.2775), (10, 10, 0.7225, 1.0), (5, 10, 0.2366, 0.7634),
    (198, 200, 0.9642, 0.9973)])
def test_wilson_interval_matches_tables(k, n, lo, hi):
    got = wilson(k, n)
    assert got == pytest.approx((lo, hi), abs=5e-4)


def test_percentiles_match_numpy():
    values = [3.0, 41.5, 7.25, 12.0, 19.0, 5.5, 30.0]
    for q in (0, 10, 50, 90, 100):
        assert percentile(values, q) == pytest.approx(float(np.percentile(values, q)))


def test_stats_counts_and_failure_reasons():
    runs = [{"success": True, "time_s": 30.0, "red_touched": 0, "red_collected": 0,
             "wall_hits": 0, "reason": "ok", "lower_bound_s": 20.0},
            {"success": False, "time_s": 60.0, "red_touched": 1, "red_collected": 0,
             "wall_hits": 2, "reason": "touched", "lower_bound_s": 30.0}]
    s = stats(runs)
    assert s["success"] == 1 and s["mean_s"] == 45.0 and s["median_s"] == 45.0
    assert s["mean_over_bound"] == pytest.approx((1.5 + 2.0) / 2)
    assert s["failures"] == {"touched": 1} and s["wall_hits"] == 2


def test_shortest_path_around_a_disc():
    assert around((-1, 0), (1, 0), (0, 0.6), 0.5) == pytest.approx(2.0)  # misses it
    expected = 2 * math.sqrt(1 - 0.25) + 0.5 * (math.pi - 2 * math.acos(0.5))
    assert around((-1, 0), (1, 0), (0, 0), 0.5) == pytest.approx(expected)


def _arena(balls):
    return Scenario("t", 5.0, 3.0, (0.45, 0.0, 0.0), ((0.05, 0.3), (0.05, -0.3)),
                    tuple(ScenarioBall(c, x, y) for c, x, y in balls), 1)


def test_lower_bound_one_ball_straight_ahead(settings):
    s = settings.sim
    sc = _arena([("blue", 3.0, 0.0)])
    home_x = 0.05 + s.release_zone_m / 2 + s.body_length_m / 2 - s.mouth_depth_m / 2
    v, omega = s.forward_full_mps, math.radians(s.turn_full_deg_s)
    expected = (3.0 - 0.45) / v + math.pi / omega + (3.0 - home_x) / v + 2.7
    assert lower_bound(sc, s, 2.7) == pytest.approx(expected)


def test_lower_bound_pays_for_going_round_a_red_ball(settings):
    s = settings.sim
    clear = lower_bound(_arena([("blue", 3.0, 0.0)]), s, 0.0)
    blocked = lower_bound(_arena([("blue", 3.0, 0.0), ("red", 2.0, 0.0)]), s, 0.0)
    assert blocked > clear


def test_lower_bound_takes_the_best_order(settings):
    s = settings.sim
    sc = _arena([("blue", 3.0, 1.0), ("blue", 3.0, -1.0)])
    one_way = lower_bound(sc, s, 0.0)
    swapped = lower_bound(_arena([("blue", 3.0, -1.0), ("blue", 3.0, 1.0)]), s, 0.0)
    assert one_way == pytest.approx(swapped)


def test_bench_three_arenas_end_to_end(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "trees.cli", "bench", "--count", "3",
                           "--seed", "0", "--planner", "both", "--jobs", "2", "--out",
                           str(tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "| success |" in proc.stdout and "mean time optimal ÷ greedy" in proc.stdout
    assert "bench: 6/6 runs done" in proc.stderr  # plain progress lines off a terminal
    runs = json.loads((tmp_path / "runs.json").read_text())
    assert len(runs["optimal"]) == len(runs["greedy"]) == 3
    assert [r["scenario"] for r in runs["optimal"]] == [r["scenario"] for r in runs["greedy"]]
    assert all(r["lower_bound_s"] < r["time_s"] for r in runs["optimal"])
    for name in ("histogram.png", "worst.png"):
        assert (tmp_path / name).stat().st_size > 1000


def test_the_suite_never_runs_evaluation_arenas():
    """The protocol: evaluation seeds 1000-1199 are refused while tests run, in this process
    and in every process it starts."""
    from sim.scenario import ScenarioError, generate
    with pytest.raises(ScenarioError, match="evaluation arena"):
        generate(1000)
    proc = subprocess.run([sys.executable, "-m", "trees.cli", "sim", "--seed", "1199",
                           "--perception", "model"], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 2 and "evaluation arena" in proc.stderr
    generate(999)  # tuning arenas are fine
