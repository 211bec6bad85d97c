"""Paired comparisons (trees/tools/compare.py and ``corral bench --compare``).

McNemar's exact p-values are checked against the two-sided binomial test's published values
(scipy.stats.binomtest(k, n, 0.5) gives the same), the t quantiles against the t table.
"""

from __future__ import annotations

import json
import math

import pytest

from corral.trees.tools.compare import compare, mcnemar_exact, paired_difference, t_quantile
from tests.command import corral


@pytest.mark.parametrize(("broken", "fixed", "p"), [
    (0, 0, 1.0), (0, 5, 0.0625), (5, 0, 0.0625), (1, 9, 0.021484375),
    (2, 10, 0.03857421875), (7, 7, 1.0), (3, 0, 0.25), (0, 10, 0.001953125),
    (20, 35, 0.05806414679240905)])
def test_mcnemar_exact_p_matches_the_binomial_test(broken, fixed, p):
    assert mcnemar_exact(broken, fixed) == pytest.approx(p, rel=1e-12)


@pytest.mark.parametrize(("df", "t"), [(1, 12.706), (2, 4.303), (3, 3.182), (5, 2.571),
                                       (10, 2.228), (30, 2.042), (120, 1.980)])
def test_t_quantile_matches_the_table(df, t):
    assert t_quantile(0.975, df) == pytest.approx(t, abs=0.004)


def test_paired_difference_interval():
    d = paired_difference([10.0, 12.0, 11.0, 13.0], [9.0, 11.5, 10.0, 12.5])
    diffs = [-1.0, -0.5, -1.0, -0.5]
    half = 3.182 * 0.28867513 / 2  # t(0.975, 3) · sd / √4
    assert d.pairs == 4 and d.mean == pytest.approx(-0.75)
    assert d.low == pytest.approx(-0.75 - half, abs=1e-3) and d.high == pytest.approx(
        -0.75 + half, abs=1e-3)
    assert sum(diffs) / 4 == d.mean
    assert math.isnan(paired_difference([1.0], [2.0]).low)


def _run(name: str, success: bool, time_s: float, kind: str | None = None) -> dict:
    return {"scenario": name, "success": success, "time_s": time_s, "reason": kind or "ok",
            "failure": {"class": kind, "evidence": "e"} if kind else None}


def test_compare_pairs_by_arena_and_names_the_flips_with_their_classes():
    before = [_run("seed-1", True, 20.0), _run("seed-2", False, 50.0, "wall hit"),
              _run("seed-3", True, 22.0), _run("seed-4", False, 60.0, "red touched")]
    after = [_run("seed-4", False, 61.0, "red touched"), _run("seed-3", False, 30.0, "gave up"),
             _run("seed-2", True, 25.0), _run("seed-1", True, 19.0)]
    c = compare(before, after)
    assert c.pairs == 4 and c.fixed == [("seed-2", "wall hit")]
    assert c.broken == [("seed-3", "gave up")] and c.p_value == 1.0
    assert c.time.pairs == 1 and c.time.mean == -1.0  # seed-1 only: both finished it
    assert (c.before_success, c.after_success) == (2, 2)


def test_bench_compare_against_itself_flips_nothing_and_with_a_setting_changed_pairs(tmp_path):
    first = tmp_path / "first"
    proc = corral("bench", "--count", "3", "--seed", "10020", "--world", "varied", "--jobs",
                  "2", "--failures", str(first))
    assert proc.returncode == 0, proc.stderr
    runs = json.loads((first / "runs.json").read_text())["optimal"]
    assert [r["scenario"] for r in runs] == ["seed-10020", "seed-10021", "seed-10022"]
    assert all(r["profile"] is not None and r["world"] == "varied" for r in runs)
    same = corral("bench", "--compare", str(first / "runs.json"), "--jobs", "2")
    assert same.returncode == 0, same.stderr
    assert "3 arenas, model perception, varied world" in same.stdout
    assert "fixed 0: none" in same.stdout and "broken 0: none" in same.stdout
    assert "McNemar's exact p = 1 (0 fixed against 0 broken)" in same.stdout
    finished = sum(r["success"] for r in runs)
    assert f"on the {finished} arenas both finished: +0.000 s" in same.stdout
    slower = tmp_path / "slower.yaml"
    slower.write_text("behaviours:\n  track:\n    push_speed: 0.2\n")
    changed = corral("bench", "--compare", str(first / "runs.json"), "--config", str(slower),
                     "--jobs", "2", "--out", str(tmp_path / "second"))
    assert changed.returncode == 0, changed.stderr
    text = (tmp_path / "second" / "compare-optimal.md").read_text()
    assert text in changed.stdout and "paired comparison (optimal, against" in text
    assert "+0.000 s [+0.000, +0.000]" not in text  # a slower push changes the times


def test_bench_compare_takes_its_arenas_from_the_runs_and_refuses_a_second_source(tmp_path):
    runs = tmp_path / "runs.json"
    runs.write_text(json.dumps({"optimal": [_run("seed-1", True, 20.0)]}))
    proc = corral("bench", "--compare", str(runs))
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
    assert "with each run's arena" in proc.stderr
    proc = corral("bench", "--compare", str(runs), "--world", "harsh")
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1
    assert "--world comes from" in proc.stderr
    proc = corral("bench", "--compare", str(tmp_path / "none.json"))
    assert proc.returncode == 2 and "none.json" in proc.stderr


def test_bench_compare_refuses_a_pair_of_two_robots_unless_told_and_then_says_so(tmp_path):
    """A --config that touches sim.* draws each arena's robot anew: the pair is two robots."""
    first = tmp_path / "first"
    proc = corral("bench", "--count", "2", "--seed", "10030", "--world", "varied", "--jobs",
                  "2", "--failures", str(first))
    assert proc.returncode == 0, proc.stderr
    other = tmp_path / "other-robots.yaml"
    other.write_text("sim:\n  worlds:\n    varied:\n      high:\n        gain_forward: 1.3\n")
    refused = corral("bench", "--compare", str(first / "runs.json"), "--config", str(other),
                     "--jobs", "2")
    assert refused.returncode == 2 and refused.stderr.count("\n") == 1, refused.stderr
    assert "arena seed-10030 would run on another robot" in refused.stderr
    assert "bench: 1/" not in refused.stderr  # refused before any mission ran
    body = tmp_path / "wider-body.yaml"
    body.write_text("sim:\n  body_width_m: 0.32\n")  # the robot's own settings, not a profile
    refused = corral("bench", "--compare", str(first / "runs.json"), "--config", str(body))
    assert refused.returncode == 2 and "seed-10030" in refused.stderr
    allowed = corral("bench", "--compare", str(first / "runs.json"), "--config", str(other),
                     "--jobs", "2", "--allow-other-robots")
    assert allowed.returncode == 0, allowed.stderr
    assert "NOT PAIRED LIKE WITH LIKE: 2 of 2 pairs ran on two different robots" in allowed.stdout
    same = corral("bench", "--compare", str(first / "runs.json"), "--jobs", "2")
    assert same.returncode == 0 and "NOT PAIRED" not in same.stdout
