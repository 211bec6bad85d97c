"""corral bench: its statistics, the honest bound, and a small run end to end."""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess

import numpy as np
import pytest

from corral.behaviours.base import STAGES
from corral.sim.oracle import around, envelope, honest_bound, nearest_first, order_time
from corral.sim.scenario import Scenario, ScenarioBall, generate, load_scenario
from corral.trees.run.simulate import simulate
from corral.trees.tools.bench_stats import percentile, stats, table, wilson
from tests.command import CORRAL
from tests.files import SCENARIOS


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


def test_stats_count_the_failures_by_their_post_mortem_class_with_the_arenas():
    runs = [{"success": True, "time_s": 30.0, "red_touched": 0, "red_collected": 0,
             "wall_hits": 0, "reason": "ok", "bound_s": 20.0, "scenario": "seed-1"},
            {"success": False, "time_s": 60.0, "red_touched": 1, "red_collected": 0,
             "wall_hits": 2, "reason": "red touched: during X", "bound_s": 30.0,
             "scenario": "seed-2", "failure": {"class": "red touched", "evidence": "x"}},
            {"success": False, "time_s": 60.0, "red_touched": 0, "red_collected": 0,
             "wall_hits": 1, "reason": "wall hit: during Y", "bound_s": 30.0,
             "scenario": "seed-3", "failure": {"class": "wall hit", "evidence": "y"}},
            {"success": False, "time_s": 60.0, "red_touched": 1, "red_collected": 0,
             "wall_hits": 0, "reason": "red touched: during Z", "bound_s": 30.0,
             "scenario": "seed-4", "failure": {"class": "red touched", "evidence": "z"}}]
    s = stats(runs)
    assert s["success"] == 1 and s["mean_s"] == 52.5 and s["median_s"] == 60.0
    assert s["mean_over_bound"] == pytest.approx((1.5 + 2.0 * 3) / 4)
    assert s["failures"] == {"red touched": 2, "wall hit": 1} and s["wall_hits"] == 3
    assert s["failure_seeds"] == {"red touched": ["seed-2", "seed-4"], "wall hit": ["seed-3"]}
    text = table({"optimal": runs})
    assert "| red touched | 2 | 2, 4 |" in text and "| every failure | 3 | |" in text


def test_shortest_path_around_a_disc():
    assert around((-1, 0), (1, 0), (0, 0.6), 0.5) == pytest.approx(2.0)  # misses it
    expected = 2 * math.sqrt(1 - 0.25) + 0.5 * (math.pi - 2 * math.acos(0.5))
    assert around((-1, 0), (1, 0), (0, 0), 0.5) == pytest.approx(expected)


def _arena(balls):
    return Scenario("t", 5.0, 3.0, (0.45, 0.0, 0.0), ((0.05, 0.3), (0.05, -0.3)),
                    tuple(ScenarioBall(c, x, y) for c, x, y in balls), 1)


# Worked by hand with the default body (0.40 x 0.30 m, mouth 0.20 m wide, 0.08 m deep),
# 0.5 m/s forward and sideways, release zone 0.30 m, green balls at y = +-0.30 m:
# fastest ground speed hypot(0.5, 0.5) = 0.70711 m/s; the centre takes a ball in from
# hypot(0.20, 0.10) = 0.22361 m; the mouth is 0.16 m ahead of the centre, so the release
# needs the centre in x <= 0.46, |y| <= 0.46.

def test_bound_one_ball_off_axis(settings):
    """Ball at (3, 1): to it 2.73908 - 0.22361 = 2.51547 m; from it to the zone
    hypot(3 - 0.46, 1 - 0.46) - 0.22361 = 2.37316 m; 4.88863 m / 0.70711 m/s."""
    assert honest_bound(_arena([("blue", 3.0, 1.0)]), settings.sim) == pytest.approx(
        6.9136, abs=1e-3)


def test_bound_two_balls_where_the_order_matters(settings):
    """A (1.5, 1) is nearer the start, B (4, -1) farther. A then B: 1.22637 + 2.75440 +
    3.35733 = 7.33810 m (10.378 s); B then A: 3.46458 + 2.75440 + 0.94817 = 7.16715 m
    (10.136 s). Nearest first takes A first; the bound takes the better order."""
    sc = _arena([("blue", 1.5, 1.0), ("blue", 4.0, -1.0)])
    env = envelope(sc, settings.sim)
    assert nearest_first(sc) == (0, 1)
    assert order_time(sc, env, (0, 1)) == pytest.approx(10.378, abs=1e-3)
    assert honest_bound(sc, settings.sim) == pytest.approx(10.136, abs=1e-3)


def test_bound_scales_with_the_runs_drive(settings):
    sc = _arena([("blue", 3.0, 1.0)])
    slow = honest_bound(sc, settings.sim, gains=(0.85, 0.85, 0.85))
    assert slow == pytest.approx(honest_bound(sc, settings.sim) / 0.85)


def test_bound_pays_for_going_round_a_red_ball_only_away_from_the_ends(settings):
    s = settings.sim
    clear = honest_bound(_arena([("blue", 3.0, 0.0)]), s)
    assert honest_bound(_arena([("blue", 3.0, 0.0), ("red", 2.0, 0.0)]), s) > clear
    # a red ball right beside the blue one may be passed by where the pick-up happens
    assert honest_bound(_arena([("blue", 3.0, 0.0), ("red", 3.0, 0.3)]), s) == clear


@pytest.mark.parametrize("world", ["ideal", "realistic"])
def test_no_simulated_run_beats_its_bound(settings, world):
    """The property that makes it a bound: every mission of the suite's tuning arenas and
    scenario files takes longer than its bound, drawn drive gains included."""
    arenas = [generate(seed) for seed in range(6)] + [
        load_scenario(f) for f in sorted(SCENARIOS.glob("*.yaml"))]
    st = dataclasses.replace(settings, sim=dataclasses.replace(settings.sim, world=world,
                                                               perception="model"))
    for sc in arenas:
        result = simulate(st, sc, None)
        faults = result.robot.world.faults
        gains = faults.gains if faults is not None else (1.0, 1.0, 1.0)
        bound = honest_bound(sc, st.sim, gains)
        assert result.summary["time_s"] > bound, sc.name
        if world == "ideal" and result.summary["success"]:  # no slip: the truth's own pace
            shares = result.stage_bounds  # each stage's motion at the fastest pace
            assert all(shares[k] <= result.stages[k] + 1e-9 for k in shares), sc.name
            assert sum(shares.values()) > bound, sc.name  # the path driven is no shorter


def test_a_mission_s_seconds_fall_into_its_stages(settings):
    """The stage profile: each stage that a whole mission passes through gets time, the
    push only after an approach, and nothing is counted twice."""
    st = dataclasses.replace(settings, sim=dataclasses.replace(settings.sim, perception="model"))
    result = simulate(st, generate(3), None)
    assert result.summary["success"]
    stages = result.stages
    for stage in ("survey", "rough turns", "approach", "push", "home", "squaring up",
                  "release"):
        assert stages.get(stage, 0.0) > 0.0, stage
    assert set(stages) <= {*STAGES, "other"}
    assert sum(stages.values()) == pytest.approx(result.summary["time_s"], abs=0.001)
    assert stages["release"] <= st.behaviours.release.lift_s + st.behaviours.release.push_s \
        + st.behaviours.release.reverse_s + 0.1


def test_bench_three_arenas_end_to_end(tmp_path):
    proc = subprocess.run([*CORRAL, "bench", "--count", "3",
                           "--seed", "0", "--planner", "both", "--jobs", "2", "--out",
                           str(tmp_path)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "| success |" in proc.stdout and "mean time optimal ÷ greedy" in proc.stdout
    assert "bench: 6/6 runs done" in proc.stderr  # plain progress lines off a terminal
    runs = json.loads((tmp_path / "runs.json").read_text())
    assert len(runs["optimal"]) == len(runs["greedy"]) == 3
    assert [r["scenario"] for r in runs["optimal"]] == [r["scenario"] for r in runs["greedy"]]
    assert all(r["bound_s"] < r["time_s"] for r in runs["optimal"])
    assert "honest bound, best order ÷ nearest first" in proc.stdout
    for name in ("histogram.png", "stages.png", "bound.png", "worst.png"):
        assert (tmp_path / name).stat().st_size > 1000
    assert "| s per mission: approach |" in proc.stdout
    assert "| stage (optimal, successes) | s per mission | bound's share, s | × share |" \
        in proc.stdout and "| the honest bound | |" in proc.stdout
    for r in runs["optimal"]:  # every simulated second is in exactly one stage
        assert sum(r["stages_s"].values()) == pytest.approx(r["time_s"], abs=0.01)


def test_the_suite_never_runs_evaluation_arenas():
    """The protocol: evaluation seeds (1000-1999, spent, and 4000-5999, every block) are
    refused while tests run, in this process and in every process it starts."""
    from corral.sim.scenario import EVALUATION_BLOCKS, EVALUATION_SEEDS, ScenarioError, generate
    spent = EVALUATION_SEEDS[0]  # 1000-1999
    for seed in (spent.start, spent.start + 399, spent.stop - 1,
                 *(seed for block in EVALUATION_BLOCKS for seed in (block.start, block[-1]))):
        with pytest.raises(ScenarioError, match="evaluation arena"):
            generate(seed)
    for seed in (spent[199], EVALUATION_BLOCKS[0].start):
        proc = subprocess.run([*CORRAL, "sim", "--seed", str(seed), "--perception", "model"],
                              capture_output=True, text=True, timeout=120)
        assert proc.returncode == 2 and "evaluation arena" in proc.stderr
    assert [block.start for block in EVALUATION_BLOCKS] == [4000, 4200, 4400, 4600, 4800, 5000,
                                                            5200, 5400, 5600, 5800]
    generate(999)  # tuning arenas are fine, and so are seeds outside every block
    generate(2000)
    generate(6000)


def test_bench_s_default_arenas_are_tuning_arenas():
    """A plain ``corral bench`` must not quietly rerun evaluation arenas."""
    from corral.sim.scenario import is_evaluation_seed, is_tuning_seed
    from corral.trees.cli import build_parser
    from corral.trees.cli.bench import DEFAULTS
    args = build_parser().parse_args(["bench"])
    assert args.seed is None and args.count is None  # unset: DEFAULTS fill them
    arenas = range(DEFAULTS["seed"], DEFAULTS["seed"] + DEFAULTS["count"])
    assert is_tuning_seed(arenas.start) and is_tuning_seed(arenas[-1])
    assert not any(is_evaluation_seed(seed) for seed in arenas)


def test_pictures_of_different_sizes_tile():
    """Trajectory pictures 443 and 455 rows high once crashed np.hstack after every mission."""
    from corral.trees.tools.bench_pictures import tile
    pictures = [np.zeros((443, 600, 3), np.uint8), np.zeros((455, 600, 3), np.uint8),
                np.zeros((300, 900, 3), np.uint8)]
    grid = tile(pictures)
    assert grid is not None and grid.shape == (455 + 600 * 300 // 900, 1200, 3)
    assert tile([]) is None


def test_a_failing_picture_costs_one_warning_line_and_nothing_else(tmp_path, monkeypatch):
    import io

    from corral.trees.tools import bench, bench_pictures
    runs = {"optimal": [{"success": True, "time_s": 20.0, "red_touched": 0, "red_collected": 0,
                         "wall_hits": 0, "reason": "ok", "bound_s": 10.0,
                         "scenario": "seed-1", "ticks": 600, "picture": None}]}

    def broken(*_args):
        raise ValueError("all the input array dimensions except for the concatenation axis")
    monkeypatch.setattr(bench_pictures, "histogram", broken)
    stream = io.StringIO()
    bench.write_figures(runs, tmp_path)
    written = bench_pictures.write_pictures(runs, tmp_path, stream)
    assert stream.getvalue().count("\n") == 1 and "histogram.png not drawn" in stream.getvalue()
    assert (tmp_path / "runs.json").is_file() and (tmp_path / "table.md").is_file()
    assert tmp_path / "stages.png" in written and tmp_path / "histogram.png" not in written


def test_bench_out_with_pictures_of_different_sizes_writes_everything_and_json_alone(tmp_path):
    """Two real runs on arenas of other shapes: their trajectory pictures differ in size."""
    arenas = tmp_path / "arenas"
    arenas.mkdir()
    text = (SCENARIOS / "report2019.yaml").read_text()
    (arenas / "long.yaml").write_text(text.replace("name: report2019", "name: long"))
    (arenas / "square.yaml").write_text(
        text.replace("name: report2019", "name: square")
        .replace("{length_m: 5.0, width_m: 3.0}", "{length_m: 5.0, width_m: 4.5}"))
    out = tmp_path / "out"
    proc = subprocess.run([*CORRAL, "bench", "--scenarios", str(arenas), "--jobs", "2",
                           "--out", str(out), "--json"], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert set(json.loads(proc.stdout)) == {"optimal"}  # stdout is the JSON alone
    runs = json.loads((out / "runs.json").read_text())["optimal"]
    import cv2
    heights = {cv2.imread(r["picture"]).shape[0] for r in runs}
    assert len(heights) == 2, heights  # the pictures do differ
    for name in ("table.md", "histogram.png", "stages.png", "worst.png"):
        assert (out / name).stat().st_size > 100, name
    assert "warning" not in proc.stderr


def test_progress_on_a_terminal_is_one_line_updated_in_place_with_the_time_left():
    import io
    import time

    from corral.trees.tools.bench import _progress
    stream = io.StringIO()
    started = time.monotonic() - 10.0  # begun 10 s ago
    _progress(5, 20, started, stream, tty=True)
    _progress(6, 20, started, stream, tty=True)
    text = stream.getvalue()
    assert "\n" not in text and text.count("\r") == 2
    assert "5/20" in text and " s left" in text
    _progress(20, 20, started, stream, tty=True)
    assert stream.getvalue().endswith("\n")
    plain = io.StringIO()
    _progress(5, 20, started, plain, tty=False)
    assert plain.getvalue() == "bench: 5/20 runs done\n"
