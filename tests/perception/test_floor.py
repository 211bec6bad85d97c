"""The camera as it is really mounted: the floor fitted in depth, balls placed on it when the
camera is off its configured mounting (render and model mode), the chassis pitching while
braking, and flat things (paper, tape, a patch on a wall) told from balls."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from corral.perception.detector import Detector
from corral.perception.floor import FloorTracker, configured, fit_plane
from corral.perception.frame import Frame
from corral.perception.geometry import deproject, floor_normal, mounting_from_floor, robot_to_camera
from corral.sim.camera import Gates, SimCamera
from corral.sim.faults import Faults
from corral.sim.render import FlatPatch
from corral.sim.scenario import Scenario, ScenarioBall
from corral.sim.world import World
from tests.synthetic import SCENES, B, Scene, frames, off_mounting

# camera off its configured mounting, each way, up to the goal's ±3° pitch, ±2° roll, ±2 cm
OFF = {"pitched down 2.5°, 1.5 cm high": (2.5, 0.0, 0.015),
       "pitched up 2.5°, 1.5 cm low": (-2.5, 0.0, -0.015),
       "3° down, rolled 2° left, 2 cm high": (3.0, 2.0, 0.02),
       "3° up, rolled 2° right, 2 cm low": (-3.0, -2.0, -0.02)}
PITCH_TOL_DEG, HEIGHT_TOL_M = 0.5, 0.01  # the calibration goal, held by every fit here


def _floor_points(mount, n: int = 160, noise: float = 0.003, seed: int = 0) -> np.ndarray:
    """Floor points as a camera so mounted sees them in the lower image, with noise."""
    rng = np.random.default_rng(seed)
    rot_up = floor_normal(mount.pitch_rad, mount.roll_rad)
    pts = []
    while len(pts) < n:
        ray = np.array([rng.uniform(-0.6, 0.6), rng.uniform(0.0, 0.38), 1.0])
        down = -(ray @ rot_up)
        if down > 1e-3:
            pts.append(ray * (mount.height_m / down + rng.normal(0, noise)))
    return np.array(pts)


@pytest.mark.parametrize("off", list(OFF.values()), ids=list(OFF))
def test_the_plane_fit_recovers_pitch_roll_and_height(settings, off):
    truth = off_mounting(settings, *off)
    pts = _floor_points(truth)
    fit = fit_plane(pts, configured(settings.camera.mounting), settings.detector.floor,
                    np.random.default_rng(1))
    assert fit is not None
    pitch, roll = mounting_from_floor(fit[0])
    assert math.degrees(abs(pitch - truth.pitch_rad)) < 0.1
    assert math.degrees(abs(roll - truth.roll_rad)) < 0.1
    assert abs(fit[1] - truth.height_m) < 0.003


def test_a_wall_filling_half_the_grid_is_not_the_floor(settings):
    truth = settings.camera.mounting
    floor = _floor_points(truth, n=80)
    wall = deproject(settings.camera.intrinsics, np.linspace(100, 1200, 80),
                     np.linspace(400, 700, 80), np.full(80, 0.6))  # a wall 0.6 m ahead
    fit = fit_plane(np.vstack([floor, wall]), configured(truth), settings.detector.floor,
                    np.random.default_rng(1))
    assert fit is not None and fit[2] >= 75
    pitch, _ = mounting_from_floor(fit[0])
    assert math.degrees(abs(pitch - truth.pitch_rad)) < 0.2


def test_too_little_floor_holds_the_last_estimate_and_configured_before_any(settings):
    mount = settings.camera.mounting
    tracker = FloorTracker(settings.detector.floor, mount)
    few = _floor_points(off_mounting(settings, 2.0), n=10)
    assert tracker.update(few).source == "configured"
    fitted = tracker.update(_floor_points(off_mounting(settings, 2.0)))
    assert fitted.source == "fitted" and math.degrees(fitted.pitch_rad) == pytest.approx(20.0,
                                                                                          abs=0.1)
    held = tracker.update(few)
    assert held.source == "held" and held.pitch_rad == fitted.pitch_rad


def _errors(settings, mount, separate_depth: bool):
    """Per rendered scene, seen from ``mount`` through a detector told only the configured
    mounting: (true range, position error) of every ball within 4 m in full view, the
    detections that are no true ball, and the floor estimates."""
    det = Detector(settings.detector, settings.camera)
    cam, r = settings.camera, settings.detector.ball_diameter_m / 2
    found, false, floors = [], 0, []
    for k, (scene, (bgr, depth)) in enumerate(zip(SCENES, frames(settings, separate_depth,
                                                                   mount=mount), strict=True)):
        extra = {}
        if separate_depth:
            from tests.synthetic import DEPTH_IMAGER, DEPTH_LEFT_OF_COLOR_M
            m = np.eye(4)
            m[0, 3] = DEPTH_LEFT_OF_COLOR_M  # colour → depth: the imager sits to its left (-x)
            extra = dict(depth_intrinsics=DEPTH_IMAGER, depth_from_color=m)
        obs = det.detect(Frame(bgr, depth, cam.intrinsics, cam.depth_scale_m, k / 30, k,
                               **extra))
        floors.append(obs.floor)
        truth = scene.truth()
        hidden = max((t for t in truth if t[0] == "blue"), key=lambda t: math.hypot(*t[1])) \
            if scene.inline else None
        for color, p in truth:
            c = robot_to_camera(np.array([[p[0], p[1], r]]), mount)[0]
            u, v = cam.fx * c[0] / c[2] + cam.cx, cam.fy * c[1] / c[2] + cam.cy
            margin = cam.fx * r / c[2]
            whole = c[2] > 0 and margin <= u < cam.width - margin and \
                margin <= v < cam.height - margin
            if not whole or math.hypot(*p) > 4.0 or (color, p) == hidden:
                continue
            near = [math.dist(p, b.xy) for b in getattr(obs, color)]
            found.append((math.hypot(*p), min(near, default=math.inf)))
        for color in ("blue", "red", "green"):
            for b in getattr(obs, color):
                false += not any(c == color and math.dist(p, b.xy) <= 0.2 for c, p in truth)
    return found, false, floors


@pytest.mark.parametrize("separate_depth", [False, True], ids=["aligned", "own depth imager"])
@pytest.mark.parametrize("off", list(OFF.values()), ids=list(OFF))
def test_balls_are_found_and_placed_with_the_camera_off_its_mounting(settings, off,
                                                                     separate_depth):
    mount = off_mounting(settings, *off)
    found, false, floors = _errors(settings, mount, separate_depth)
    assert false == 0
    assert all(err <= (0.03 if rng <= 2.0 else 0.06) for rng, err in found), found
    last = floors[-1]
    assert last.source == "fitted"
    assert math.degrees(abs(last.pitch_rad - mount.pitch_rad)) <= PITCH_TOL_DEG
    assert math.degrees(abs(last.roll_rad - mount.roll_rad)) <= PITCH_TOL_DEG
    assert abs(last.height_m - mount.height_m) <= HEIGHT_TOL_M


def test_without_the_floor_fit_a_pitched_camera_loses_the_far_balls(settings):
    """What the fit is for: the same frames through the configured mounting alone."""
    d = dataclasses.replace(settings.detector,
                            floor=dataclasses.replace(settings.detector.floor, enabled=False))
    fixed = dataclasses.replace(settings, detector=d)
    found, _, _ = _errors(fixed, off_mounting(settings, 2.5, 0.0, 0.015), False)
    assert sum(err > 0.06 for _, err in found) >= 5


def _model_camera(settings, world_faults: dict, pose=(0.45, 0.0, 0.0), balls=()):
    sc = Scenario("t", 5.0, 3.0, pose, ((0.05, 0.3), (0.05, -0.3)), tuple(balls), 3)
    profile = dataclasses.replace(settings.sim.worlds.ideal, **world_faults)
    faults = Faults(profile, 3, (5.0, 3.0), 0.25)
    world = World(sc, settings.sim, faults=faults)
    return SimCamera(world, settings.camera, settings.sim, Gates.of(settings.detector), seed=3,
                     faults=faults), world, faults


@pytest.mark.parametrize("off", list(OFF.values()), ids=list(OFF))
def test_model_mode_places_balls_on_the_floor_it_fits(settings, off):
    balls = (ScenarioBall("blue", 1.8, 0.3), ScenarioBall("red", 3.2, -0.5),
             ScenarioBall("blue", 4.2, 0.6))
    pitch, roll, height = off
    cam, world, faults = _model_camera(settings, dict(
        mount_pitch_deg=abs(pitch), mount_roll_deg=abs(roll), mount_height_m=abs(height)),
        balls=balls)
    faults.mount_error = (math.radians(pitch), math.radians(roll), height)
    obs = [cam.observe() for _ in range(3)][-1]
    truth = cam.mounting()
    assert math.degrees(abs(obs.floor.pitch_rad - truth.pitch_rad)) <= PITCH_TOL_DEG
    assert abs(obs.floor.height_m - truth.height_m) <= HEIGHT_TOL_M
    seen = [*obs.blue, *obs.red]
    assert len(seen) == 3
    for b in balls:
        p = (b.x - 0.45, b.y)
        err = min(math.dist(p, s.xy) for s in seen)
        assert err <= (0.03 if math.hypot(*p) <= 2.0 else 0.06), (b, err)


def test_the_chassis_pitches_while_braking_and_the_fit_follows_it(settings):
    cam, world, faults = _model_camera(settings, dict(chassis_pitch_deg_per_mps2=0.3),
                                       balls=(ScenarioBall("blue", 3.5, 0.2),))
    from corral.transport.codec import STOP, MotionCommand
    for _ in range(45):  # full speed ahead
        world.step(MotionCommand(forward=1.0), 1 / 30)
    world.step(STOP, 1 / 30)  # full braking
    pitched = world.chassis_pitch
    assert math.degrees(pitched) > 0.5  # nose down, a degree or so
    obs = cam.observe()
    assert obs.floor.pitch_rad - settings.camera.mounting.pitch_rad == pytest.approx(
        pitched, abs=math.radians(0.2))
    ball = obs.blue[0]
    assert math.dist(ball.xy, (3.5 - world.pose[0], 0.2 - world.pose[1])) < 0.05


def _flat(color: str, x: float, y: float, kind: str) -> FlatPatch:
    """A ball-sized paper disc, or a strip of tape 2.5 cm × 30 cm at 30°, on the floor."""
    if kind == "disc":
        return FlatPatch((x, y, 0.0005), (0, 0, 1), (1, 0, 0), 0.036, 0.036, color)
    a = math.radians(30)
    return FlatPatch((x, y, 0.0005), (0, 0, 1), (math.cos(a), math.sin(a), 0), 0.15, 0.0125,
                     color, disc=False)


FLATS = tuple(_flat(color, 0.45 + x, y, kind)
              for kind, row in (("disc", 0), ("tape", 1))
              for color, (x, y) in zip(("blue", "red", "green"),
                                       ((0.9 + row, 0.25), (1.4 + row, -0.3), (2.0 + row, 0.1)),
                                       strict=True))
FLAT_SCENES = (
    Scene((0.45, 0.0, 0.0), (), flats=FLATS[:3]),
    Scene((0.45, 0.0, 0.0), (), flats=FLATS[3:]),
    Scene((0.45, 0.0, 0.0), (), flats=tuple(_flat(c, 0.45 + x, y, "disc") for c, (x, y) in (
        ("blue", (0.5, 0.05)), ("red", (0.6, -0.15)), ("green", (0.75, 0.2))))),
    # a ball-sized blue patch on the far wall at ball height, and a red one on a side wall
    Scene((2.5, 0.0, 0.0), (), flats=(
        FlatPatch((5.0, 0.1, 0.036), (-1, 0, 0), (0, 1, 0), 0.036, 0.036, "blue"),
        FlatPatch((3.6, 1.5, 0.04), (0, -1, 0), (1, 0, 0), 0.036, 0.036, "red"))),
    # and balls beside the flat things: none of them lost
    Scene((0.45, 0.0, 0.0), (B("blue", 1.7, 0.3), B("red", 2.3, -0.35), B("blue", 3.5, 0.6)),
          flats=FLATS[:3]),
)


@pytest.mark.parametrize("mount_off", [(0.0, 0.0, 0.0), (2.5, 1.0, 0.015)],
                         ids=["as configured", "off its mounting"])
def test_flat_things_are_not_balls_and_no_ball_is_lost(settings, mount_off):
    det = Detector(settings.detector, settings.camera)
    cam = settings.camera
    mount = off_mounting(settings, *mount_off)
    for k, (scene, (bgr, depth)) in enumerate(zip(
            FLAT_SCENES, frames(settings, False, mount=mount, scenes=FLAT_SCENES), strict=True)):
        obs = det.detect(Frame(bgr, depth, cam.intrinsics, cam.depth_scale_m, k / 30, k))
        seen = [(c, b.xy) for c in ("blue", "red", "green") for b in getattr(obs, c)]
        truth = scene.truth()
        assert len(seen) == len(truth), (k, seen, truth)
        for color, p in truth:
            assert any(c == color and math.dist(p, q) < 0.06 for c, q in seen), (k, color, p)
