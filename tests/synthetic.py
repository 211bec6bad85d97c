"""Synthetic RGB-D scenes with known ball poses, rendered by the embedded world's renderer,
for perception tests and benchmarks."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from corral.behaviours.algorithms.calibrate_drive import Move
from corral.perception.frame import Intrinsics, Mounting
from corral.perception.geometry import Pose2, to_frame
from corral.perception.recording import StreamSpec
from corral.sim.render import FlatPatch, Renderer, RenderNoise, SceneBall
from corral.trees.settings import Settings

NOISE = RenderNoise(depth_coeff_per_m=0.001, color_sigma=3.0, rim_cos=0.2, bank=4)
DEPTH_IMAGER = Intrinsics(848, 480, 430.0, 430.0, 424.0, 240.0)
DEPTH_LEFT_OF_COLOR_M = 0.015


@dataclass(frozen=True)
class Scene:
    """The robot's world pose (x, y, yaw) and the balls around it."""

    pose: tuple[float, float, float]
    balls: tuple[SceneBall, ...]
    inline: bool = False  # two blue balls in line, the far one partly hidden
    flats: tuple[FlatPatch, ...] = ()  # flat coloured things: no ball among them

    def truth(self) -> list[tuple[str, tuple[float, float]]]:
        return [(b.color, to_frame((b.x, b.y), self.pose[:2], self.pose[2])) for b in self.balls]


def B(color: str, x: float, y: float) -> SceneBall:  # noqa: N802
    return SceneBall(x, y, color)


SCENES = (
    Scene((0.45, 0.0, 0.0), ()),  # the empty arena
    Scene((0.45, 0.0, 0.0), (B("blue", 1.6, 0.3), B("red", 2.2, -0.4), B("blue", 3.2, 0.9),
                             B("red", 3.6, -1.0), B("blue", 4.4, -0.2))),
    Scene((0.45, 0.0, 0.0), (B("blue", 2.4, 0.2), B("blue", 2.9, 0.2 * 2.45 / 1.95),
                             B("red", 3.5, -0.8)), inline=True),
    Scene((2.6, 0.1, math.pi), (B("green", 0.05, 0.30), B("green", 0.05, -0.30),
                                B("red", 1.4, 0.5))),
    Scene((1.2, -0.5, 0.5), (B("blue", 2.0, 0.1), B("red", 2.6, 0.5), B("blue", 3.1, 1.0))),
    Scene((3.0, 0.8, -1.2), (B("blue", 3.4, -0.3), B("red", 3.9, -1.0))),
    Scene((0.9, 0.6, -0.3), (B("red", 1.8, 0.2), B("blue", 2.5, -0.2), B("blue", 4.6, -0.8))),
    Scene((0.45, 0.0, 0.0), ()),
)


def renderers(settings: Settings, seed: int = 3) -> tuple[Renderer, Renderer]:
    """The colour camera's renderer and one for a separate depth imager 15 mm to its left."""
    cam, sim = settings.camera, (5.0, 3.0)
    color = Renderer(cam.intrinsics, cam.mounting, sim, 0.25, 0.036, cam.depth_scale_m, NOISE,
                     seed)
    m = cam.mounting
    depth_mount = Mounting(m.forward_m, m.left_m + DEPTH_LEFT_OF_COLOR_M, m.height_m,
                           m.pitch_rad)
    depth = Renderer(DEPTH_IMAGER, depth_mount, sim, 0.25, 0.036, cam.depth_scale_m, NOISE,
                     seed + 1)
    return color, depth


def off_mounting(settings: Settings, pitch_deg: float = 0.0, roll_deg: float = 0.0,
                 height_m: float = 0.0) -> Mounting:
    """The configured mounting, off by these."""
    m = settings.camera.mounting
    return dataclasses.replace(m, pitch_rad=m.pitch_rad + math.radians(pitch_deg),
                               roll_rad=m.roll_rad + math.radians(roll_deg),
                               height_m=m.height_m + height_m)


def frames(settings: Settings, separate_depth: bool, seed: int = 3,
           mount: Mounting | None = None, scenes: tuple[Scene, ...] = SCENES):
    """(colour, depth) for each scene; depth aligned to colour, or from its own imager;
    seen from ``mount`` (default: the configured mounting)."""
    color_r, depth_r = renderers(settings, seed)
    rng = np.random.default_rng(seed)
    m = mount or settings.camera.mounting
    depth_m = dataclasses.replace(m, left_m=m.left_m + DEPTH_LEFT_OF_COLOR_M)
    for scene in scenes:
        bgr, depth = color_r.render(scene.pose, scene.balls, rng, m, scene.flats)
        if separate_depth:
            _, depth = depth_r.render(scene.pose, scene.balls, rng, depth_m, scene.flats)
        yield bgr, depth


def spec(settings: Settings, separate_depth: bool, color_format: str) -> StreamSpec:
    cam = settings.camera
    if not separate_depth:
        return StreamSpec(cam.intrinsics, cam.intrinsics, color_format, cam.depth_scale_m,
                          cam.fps)
    return StreamSpec(cam.intrinsics, DEPTH_IMAGER, color_format, cam.depth_scale_m, cam.fps,
                      (-DEPTH_LEFT_OF_COLOR_M, 0.0, 0.0))


def with_detector(settings: Settings, **changes: object) -> Settings:
    return dataclasses.replace(settings, detector=dataclasses.replace(settings.detector,
                                                                      **changes))


DRIVE_SPEEDS = (0.43, 0.57, math.radians(104.0))  # forward m/s, left m/s, turn rad/s at full scale


def drive_moves(speeds, tau, dead, noise, rng, dt=1 / 30, mix=None, stall=None):
    """Moves and poses of a first-order drive with ``speeds`` (forward m/s, left m/s, turn
    rad/s at full scale), time constant ``tau`` and dead time ``dead``, seen with noise.

    ``mix[i][j]``: the share of a command on axis i that drives axis j (the identity by
    default: a miswired frame or a misaligned roller otherwise). ``stall``: (move, from, to)
    seconds into that move during which the wheels do not turn."""
    mix = np.eye(3) if mix is None else np.array(mix, dtype=float)
    moves, samples = [], []
    t, pose, vel = 0.0, Pose2(1.6, 0.0, math.pi), np.zeros(3)
    plan = [(axis, sign * c) for axis in ("forward", "left", "turn") for c in (0.3, 0.6)
            for sign in (1, -1)]
    for k, (axis, command) in enumerate(plan):
        hold = 0.6 / abs(command)
        began, stopped, settled = t + 1.0, t + 1.0 + hold, t + 1.0 + hold + 1.6
        moves.append(Move(f"m{k}", axis, command, began, stopped, settled))
        while t < settled:
            on = began + dead <= t < stopped + dead
            if stall is not None and stall[0] == k and stall[1] <= t - began < stall[2]:
                on = False
            target = np.zeros(3)
            target["forward left turn".split().index(axis)] = command if on else 0.0
            vel += (1 - math.exp(-dt / tau)) * (target @ mix * np.array(speeds) - vel)
            pose = pose.compose(Pose2(vel[0] * dt, vel[1] * dt, vel[2] * dt))
            t += dt
            seen = Pose2(*(np.array(pose) + rng.normal(0.0, noise, 3) * (0.01, 0.01, 0.005)))
            samples.append((t, seen))
    return moves, samples
