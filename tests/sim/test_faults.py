"""The world as a real robot errs, one fault at a time, through the whole tree; the
believed and the true path in the picture; and what the fault model does alone."""

from __future__ import annotations

import dataclasses
import multiprocessing
import os

import cv2
import numpy as np
import pytest

from corral.sim.faults import Faults
from corral.sim.scenario import generate
from corral.sim.trajectory import BELIEVED_BGR
from corral.transport.codec import MotionCommand
from corral.trees.run.simulate import simulate

# each fault alone, at its realistic size (the stall and drop rates a little larger)
FAULTS = {"drive gain low": dict(gain_bias=0.85), "drive gain high": dict(gain_bias=1.15),
          "slip and yaw drift": dict(slip=0.05, yaw_drift_deg_s=1.5),
          "latency and dead band": dict(latency_max_s=0.06, dead_band=0.03),
          "missed detections": dict(miss=0.05),
          "false blobs and distractors": dict(false_blobs=0.3, distractors=2),
          "frame drops": dict(frame_drop=0.05),
          "camera stalls": dict(stalls_per_min=6.0, stall_max_s=0.5),
          "camera off its mounting": dict(mount_pitch_deg=1.5, mount_roll_deg=1.0,
                                          mount_height_m=0.01),
          "chassis pitching": dict(chassis_pitch_deg_per_mps2=0.3),
          "camera latency": dict(camera_latency_min_s=0.04, camera_latency_max_s=0.08,
                                 camera_latency_jitter_s=0.008),
          "motion blur (rendered)": dict(exposure_s=0.010, perception="render")}
ARENAS = range(0, 10)  # tuning arenas


def with_fault(settings, perception: str = "model", **fault):
    """The ideal world with one fault, as the realistic profile."""
    profile = dataclasses.replace(settings.sim.worlds.ideal, **fault)
    sim = dataclasses.replace(settings.sim, perception=perception, world="realistic",
                              worlds=dataclasses.replace(settings.sim.worlds,
                                                         realistic=profile))
    return dataclasses.replace(settings, sim=sim)


def _run(job: tuple[str, int]) -> bool:
    name, seed = job
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {seed % max(1, os.cpu_count() or 1)})
    from corral.trees.settings import load_settings
    return simulate(with_fault(load_settings(), **FAULTS[name]), generate(seed)).summary[
        "success"]


@pytest.fixture(scope="module")
def outcomes() -> dict[str, list[bool]]:
    jobs = [(name, seed) for name in FAULTS for seed in ARENAS]
    with multiprocessing.get_context("spawn").Pool(min(2, os.cpu_count() or 1)) as pool:
        results = pool.map(_run, jobs)
    return {name: [ok for (n, _), ok in zip(jobs, results, strict=True) if n == name]
            for name in FAULTS}


@pytest.mark.parametrize("fault", list(FAULTS))
def test_the_mission_succeeds_with_each_fault_alone(outcomes, fault):
    """The calibration corners' goal is 95 %: on 10 arenas, at most one failure."""
    assert sum(outcomes[fault]) >= 9, outcomes[fault]


def test_harsh_picture_shows_the_true_and_the_believed_path(settings, tmp_path):
    st = dataclasses.replace(settings, sim=dataclasses.replace(settings.sim,
                                                               perception="model",
                                                               world="harsh"))
    simulate(st, generate(5), tmp_path)
    img = cv2.imread(str(tmp_path / "trajectory.png"))
    believed = np.all(img == np.array(BELIEVED_BGR, np.uint8), axis=2).sum()
    assert believed > 200, "the believed path is drawn"


def test_the_ideal_profile_changes_nothing(settings):
    f = Faults(settings.sim.worlds.ideal, 3, (5.0, 3.0), 0.25)
    assert f.ideal and f.distractors == () and f.gains == (1.0, 1.0, 1.0)
    cmd = MotionCommand(forward=0.01, turn=0.3)
    assert f.command(cmd, 0.0) is cmd and f.velocity((0.1, 0.0, 0.2)) == (0.1, 0.0, 0.2)
    assert all(f.frame_comes(k / 30, 1 / 30) for k in range(300))


def test_the_realistic_profile_draws_its_faults_from_the_seed(settings):
    p = settings.sim.worlds.realistic
    a, b = Faults(p, 3, (5.0, 3.0), 0.25), Faults(p, 3, (5.0, 3.0), 0.25)
    assert a.gains == b.gains and a.latency_s == b.latency_s  # repeats to the bit
    assert all(abs(g - 1) <= p.gain_spread for g in a.gains)
    assert 0 <= a.latency_s <= p.latency_max_s and len(a.distractors) == p.distractors
    assert all(d.z - d.radius > 0.25 for d in a.distractors)  # above the wall
    # latency: the wheels act on a command only once it is latency_s old
    late = Faults(dataclasses.replace(p, latency_max_s=0.1, dead_band=0.0), 4, (5, 3), 0.25)
    go = MotionCommand(forward=0.5)
    assert late.command(go, 0.0).forward == 0.0
    assert late.command(go, late.latency_s + 1e-6).forward == 0.5
    # dead band: small commands do not move the wheels
    small = MotionCommand(forward=0.5 * p.dead_band)
    a.command(small, 10.0)
    assert a.command(small, 11.0).forward == 0.0 and a.command(go, 12.0).forward == 0.0
    assert a.command(go, 13.0).forward == 0.5
    frames = [a.frame_comes(k / 30, 1 / 30) for k in range(3000)]
    assert 0.9 < sum(frames) / len(frames) < 1.0  # drops and stalls, not too many


def test_the_varied_world_draws_a_whole_robot_for_each_run_within_its_ranges(settings):
    from dataclasses import fields

    from corral.sim.config import WorldProfile
    varied = dataclasses.replace(settings.sim, world="varied")
    low, high = settings.sim.worlds.varied.low, settings.sim.worlds.varied.high
    draws = [varied.profile_for(seed) for seed in range(40)]
    assert varied.profile_for(7) == varied.profile_for(7)  # the same run, the same robot
    for f in fields(WorldProfile):
        values = [getattr(d, f.name) for d in draws]
        assert all(getattr(low, f.name) <= v <= getattr(high, f.name) for v in values), f.name
        if getattr(low, f.name) < getattr(high, f.name):
            assert len(set(values)) > 1, f.name  # each run draws it anew
    biases = [d.gain_bias for d in draws]
    assert min(biases) < 0.9 and max(biases) > 1.1  # the 0.85-1.15
    assert max(d.response_time_s for d in draws) > 0.3  # slow wheels among them
    # the world follows its drawn response time; the named worlds keep sim.response_time_s
    assert varied.response_s(draws[0]) == draws[0].response_time_s
    assert settings.sim.response_s(settings.sim.profile_for(0)) == settings.sim.response_time_s
    f = Faults(draws[3], 3, (5.0, 3.0), 0.25)
    assert not f.ideal and all(abs(g / draws[3].gain_bias - 1) <= draws[3].gain_spread + 1e-9
                               for g in f.gains)


def test_a_mission_runs_in_the_varied_world(settings):
    varied = dataclasses.replace(settings, sim=dataclasses.replace(
        settings.sim, world="varied", perception="model"))
    result = simulate(varied, generate(5))
    assert result.summary["world"] == "varied" and result.summary["ticks"] > 100


def test_the_perception_model_drops_what_is_not_on_the_floor(settings):
    """A red thing over the far wall, in view: the floor-plane check drops it in the model
    as the detector would in an image; without the check it would be a red ball."""
    from corral.sim.camera import Gates, SimCamera
    from corral.sim.faults import Distractor
    from corral.sim.world import World
    sim = dataclasses.replace(settings.sim, world="realistic")
    sc = dataclasses.replace(generate(3), balls=())
    world = World(sc, sim)
    world.pose = [3.0, 0.0, 0.0]
    faults = Faults(dataclasses.replace(sim.worlds.ideal, miss=0.0, distractors=0,
                                        false_blobs=0.0, roll=0.1), 3, (5.0, 3.0), 0.25)
    faults.ideal = False
    faults.distractors = (Distractor(5.5, 0.0, 0.32, 0.036, "red"),)
    d = settings.detector

    def seen(tolerance: float) -> int:
        gates = Gates.of(dataclasses.replace(d, floor_tolerance_m=tolerance))
        cam = SimCamera(world, settings.camera, sim, gates, seed=3, faults=faults)
        return len(cam.observe().red)
    assert seen(10.0) == 1 and seen(d.floor_tolerance_m) == 0


def test_late_frames_arrive_in_order_after_the_runs_latency_stamped_at_capture(settings):
    p = settings.sim.worlds.realistic
    f = Faults(p, 5, (5.0, 3.0), 0.25)
    assert p.camera_latency_min_s <= f.camera_latency_s <= p.camera_latency_max_s
    captures = [k / 30 for k in range(300)]
    arrivals = [f.delivery(t) for t in captures]
    assert arrivals == sorted(arrivals)  # no frame overtakes another
    late = [a - t for a, t in zip(arrivals, captures, strict=True)]
    assert all(abs(x - f.camera_latency_s) <= p.camera_latency_jitter_s + 1e-9 for x in late)


def test_the_render_mode_camera_delivers_frames_late_and_stamped_at_capture(settings):
    from corral.sim.camera import Gates, SimCamera
    from corral.sim.world import World
    sc = generate(3)
    profile = dataclasses.replace(settings.sim.worlds.ideal, camera_latency_min_s=0.07,
                                  camera_latency_max_s=0.07)
    faults = Faults(profile, 3, (sc.length, sc.width), 0.25)
    world = World(sc, settings.sim, faults=faults)
    cam = SimCamera(world, settings.camera, settings.sim, Gates.of(settings.detector), seed=3,
                    faults=faults)
    got = []
    for _ in range(6):
        frame = cam.frame()
        got.append(None if frame is None else (world.time, frame.stamp))
        world.step(MotionCommand(), 1 / 30)
    # 70 ms late, ticks 33 ms apart: each frame is handed over on the third tick after it
    assert got[:3] == [None, None, None]
    assert all(now - stamp == pytest.approx(3 / 30) for now, stamp in got[3:])
