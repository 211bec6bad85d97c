"""corral sim's loop (trees/run/simulate.py): the same seed gives the same run; its files and
its picture; whole rendered missions."""

from __future__ import annotations

import dataclasses
import json
import math
import multiprocessing
import os
import re

import cv2
import numpy as np

from corral.sim.scenario import generate
from corral.transport.client import MyRioClient
from corral.transport.codec import MotionCommand
from corral.trees.run.simulate import simulate
from tests.conftest import link_to
from tests.mission_harness import model_settings, simulated_robot


def _scripted_run(settings, seed):
    sc = dataclasses.replace(generate(seed), seed=seed)
    robot = simulated_robot(settings, sc)
    script = [MotionCommand(forward=0.6)] * 90 + [MotionCommand(turn=0.4)] * 40 + [
        MotionCommand(forward=0.5, left=0.2)] * 100
    obs = []
    with MyRioClient(link_to(settings, robot.port)) as client:
        robot.connected()
        for cmd in script:
            client.send(cmd)
            robot.advance()
            obs.append(robot.observation())
    frame = robot.frame()
    robot.close()
    return robot.summary("scripted", len(script), "script done"), tuple(robot.world.pose), \
        obs, frame


def test_same_seed_same_run_to_the_bit(settings):
    a, b = _scripted_run(settings, 11), _scripted_run(settings, 11)
    assert a[0] == b[0] and a[1] == b[1] and a[2] == b[2]
    assert np.array_equal(a[3].color, b[3].color) and np.array_equal(a[3].depth, b[3].depth)


def test_a_mission_out_of_time_ends_with_its_reason(settings):
    """The world ends a run at sim.time_limit_s and says so in the summary."""
    import dataclasses

    from corral.sim.scenario import generate
    from corral.trees.run.simulate import simulate
    short = dataclasses.replace(settings, sim=dataclasses.replace(
        settings.sim, perception="model", time_limit_s=3.0))
    summary = simulate(short, generate(2)).summary
    assert not summary["success"] and summary["failure"]["class"] == "time limit"
    assert re.match(r"time limit: 2\.\d s of 3 in approach; at the end ", summary["reason"])


def test_same_seed_same_summary(settings):
    st = model_settings(settings)
    a, b = simulate(st, generate(4)).summary, simulate(st, generate(4)).summary
    assert a == b


def test_a_run_writes_its_files(settings, tmp_path):
    s = simulate(settings, generate(1), tmp_path).summary
    for name in ("summary.json", "ticks.jsonl", "trajectory.png", "tree.json"):
        assert (tmp_path / name).is_file()
    assert json.loads((tmp_path / "summary.json").read_text()) == s


def _render_run(job: tuple[int, str]) -> dict:
    seed, world = job
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {seed % max(1, os.cpu_count() or 1)})
    from corral.trees.settings import load_settings
    st = load_settings()
    st = dataclasses.replace(st, sim=dataclasses.replace(st.sim, world=world))
    return simulate(st, generate(seed)).summary


def _rendered(world: str, seeds: range) -> list[dict]:
    """Fully rendered missions on tuning arenas."""
    with multiprocessing.get_context("spawn").Pool(min(2, os.cpu_count() or 1)) as pool:
        summaries = pool.map(_render_run, [(seed, world) for seed in seeds])
    done = sum(s["success"] for s in summaries)
    mean = sum(s["time_s"] for s in summaries) / len(summaries)
    print(f"\nrendered missions ({world}): {done} of {len(seeds)} succeeded, mean {mean:.1f} s")
    return summaries


def test_rendered_missions_in_the_realistic_world_meet_the_goal():
    """Goal: 95 % with full rendering in the realistic world; on 10 tuning arenas, at most
    one failure (the same rule as the faults alone)."""
    summaries = _rendered("realistic", range(100, 110))
    assert sum(s["success"] for s in summaries) >= 9


def test_trajectory_picture_is_drawn(settings, tmp_path):
    simulate(model_settings(settings), generate(2), tmp_path)
    img = cv2.imread(str(tmp_path / "trajectory.png"))
    assert img is not None and img.shape[1] > 800
    assert math.isfinite(float(img.mean()))
