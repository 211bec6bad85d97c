"""What the simulated robot's camera gives: rendered RGB-D Frames, or (``--perception model``)
an Observation computed geometrically with the same field of view, occlusion and noise."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from perception.frame import CameraSettings, Frame
from perception.geometry import camera_rotation, camera_to_robot
from perception.observation import Ball, Observation
from sim.config import SimSettings
from sim.render import Renderer, RenderNoise, SceneBall
from sim.scenario import BALL_RADIUS_M
from sim.world import World


@dataclass(frozen=True)
class Gates:
    """The detector's gates, which the perception model applies as the detector would."""

    min_range_m: float
    max_range_m: float
    blue_min_range_m: float
    hidden_ratio: float
    floor_tolerance_m: float


class SimCamera:
    def __init__(self, world: World, camera: CameraSettings, s: SimSettings, gates: Gates,
                 seed: int) -> None:
        self.world, self.camera, self.gates = world, camera, gates
        self.s = s
        self.rng = np.random.default_rng(seed)
        self.number = 0
        self._renderer: Renderer | None = None
        self.noise = RenderNoise(s.depth_noise_per_m, s.color_noise, s.rim_cos, s.noise_bank)
        self._rot = camera_rotation(camera.mounting.pitch_rad).tolist()

    def scene(self) -> list[SceneBall]:
        w = self.world
        out = [SceneBall(b.x, b.y, b.color) for b in w.balls if b.state == "floor"]
        return out + [SceneBall(x, y, "green") for x, y in w.scenario.green]

    def frame(self) -> Frame:
        """Render what the camera sees now."""
        if self._renderer is None:  # built on first use: the model mode never needs it
            sc = self.world.scenario
            self._renderer = Renderer(self.camera.intrinsics, self.camera.mounting,
                                      (sc.length, sc.width), self.s.wall_height_m,
                                      BALL_RADIUS_M, self.camera.depth_scale_m, self.noise,
                                      seed=sc.seed)
        color, depth = self._renderer.render(tuple(self.world.pose), self.scene(), self.rng)
        return Frame(color=color, depth=depth, intrinsics=self.camera.intrinsics,
                     depth_scale_m=self.camera.depth_scale_m, stamp=self.world.time,
                     number=self._next_number())

    def _next_number(self) -> int:
        self.number += 1
        return self.number - 1

    def observe(self) -> Observation:
        """The perception model: who is in view, who hides whom, with sensor-like noise."""
        cam, g = self.camera, self.gates
        intr, mount = cam.intrinsics, cam.mounting
        x, y, yaw = self.world.pose
        scene = self.scene()
        cy, sy = math.cos(yaw), math.sin(yaw)
        rot = self._rot  # robot → optical, as plain floats: a handful of balls per tick
        off = (mount.forward_m, mount.left_m, mount.height_m)
        noise = self.rng.standard_normal((len(scene), 3)).tolist()
        seen = []
        for ball, n in zip(scene, noise, strict=True):
            dx, dy = ball.x - x, ball.y - y
            p = (cy * dx + sy * dy - off[0], -sy * dx + cy * dy - off[1],
                 BALL_RADIUS_M - off[2])
            c = [rot[0][i] * p[0] + rot[1][i] * p[1] + rot[2][i] * p[2] for i in range(3)]
            if c[2] <= BALL_RADIUS_M:
                continue
            u, v = intr.fx * c[0] / c[2] + intr.cx, intr.fy * c[1] / c[2] + intr.cy
            dist = math.sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2])
            cos_t = c[2] / dist
            r = intr.fx * math.tan(math.asin(BALL_RADIUS_M / dist)) / (cos_t * cos_t)
            if not (r <= u < intr.width - r and r <= v < intr.height - r):
                continue  # a ball cut by the image border fails the detector's size check
            seen.append([dist, ball.color, u, v, r, c, False, n])
        seen.sort(key=lambda t: t[0])
        kept: list[list] = []
        for item in seen:
            dist, color, u, v, r = item[:5]
            hidden = False
            for near in kept:
                d = math.hypot(u - near[2], v - near[3])
                if d < near[4]:
                    hidden = True  # its centre is behind a nearer ball
                elif d < near[4] + r and near[1] == color:
                    hidden = True  # merged into the nearer blob of the same colour
                    ratio = (d + near[4] + r) / (2 * near[4])
                    near[6] = near[6] or (color == "blue" and ratio > g.hidden_ratio)
            if not hidden:
                kept.append(item)
        found: dict[str, list[Ball]] = {"blue": [], "red": [], "green": []}
        centres, names, twos, radii = [], [], [], []
        for dist, color, u, v, r, c, two, n in kept:
            z = c[2] - BALL_RADIUS_M * c[2] / dist  # optical depth of the nearest surface
            if not g.min_range_m <= z <= g.max_range_m:
                continue
            if color == "blue" and z < g.blue_min_range_m:
                continue
            un = u + self.s.model_pixel_noise * n[0]
            vn = v + self.s.model_pixel_noise * n[1]
            zn = z + self.s.depth_noise_per_m * z * z * n[2] / max(1.0, r / 2)
            ray = ((un - intr.cx) / intr.fx, (vn - intr.cy) / intr.fy, 1.0)
            norm = math.sqrt(ray[0] ** 2 + ray[1] ** 2 + 1.0)
            centres.append([ray[i] * (zn + BALL_RADIUS_M / norm) for i in range(3)])
            names.append(color)
            twos.append(two)
            radii.append(r)
        hidden_index = None
        if centres:
            robot_pts = camera_to_robot(np.array(centres), mount).tolist()
            for (rx, ry, rz), c, color, two, r in zip(robot_pts, centres, names, twos, radii,
                                                      strict=True):
                if abs(rz - BALL_RADIUS_M) > g.floor_tolerance_m:
                    continue  # the detector's floor-plane check
                if two:
                    hidden_index = len(found["blue"])
                found[color].append(Ball(rx, ry, math.sqrt(sum(v * v for v in c)), r))
        return Observation(stamp=self.world.time, blue=tuple(found["blue"]),
                           red=tuple(found["red"]), green=tuple(found["green"]),
                           blue_hidden_behind=hidden_index, frame=self._next_number())
