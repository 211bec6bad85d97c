"""The simulated robot's camera: rendered RGB-D Frames, or a geometric Observation.

What the simulated robot's camera gives: rendered RGB-D Frames, or (``--perception model``)
an Observation computed geometrically with the same field of view, occlusion and noise.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from dataclasses import dataclass

import cv2
import numpy as np

from corral.perception.detector import DetectorSettings
from corral.perception.floor import FloorSettings, FloorTracker, grid_points, sample_grid
from corral.perception.frame import CameraSettings, Frame, Intrinsics, Mounting
from corral.perception.geometry import (
    Pose2,
    camera_rotation,
    camera_to_robot,
    project,
    robot_to_camera,
    to_frame,
)
from corral.perception.observation import COLORS, Ball, Observation
from corral.sim.config import SimSettings
from corral.sim.faults import Faults
from corral.sim.render import BALL_HSV, Renderer, RenderNoise, SceneBall, hsv_to_bgr
from corral.sim.scenario import BALL_RADIUS_M
from corral.sim.world import World


@dataclass(frozen=True)
class Gates:
    """The detector's gates, which the perception model applies as the detector would."""

    min_range_m: float
    max_range_m: float
    blue_min_range_m: float
    hidden_ratio: float
    floor_tolerance_m: float
    floor: FloorSettings

    @classmethod
    def of(cls, d: DetectorSettings) -> Gates:
        """The gates of these detector settings."""
        return cls(d.min_range_m, d.max_range_m, d.blue_min_range_m, d.hidden_ratio,
                   d.floor_tolerance_m, d.floor)


PITCH_STEP_RAD = math.radians(0.1)  # rendered mountings are rounded to this (views are cached)


class SimCamera:
    """The simulated camera, mounted as the world's faults say, delivering late.

    The simulated camera, mounted as the world's faults say (the controller is told only
    the configured mounting); frames reach the controller after its latency.
    """

    def __init__(self, world: World, camera: CameraSettings, sim: SimSettings, gates: Gates,
                 seed: int, faults: Faults | None = None) -> None:
        self.world, self.camera, self.gates = world, camera, gates
        self.sim, self.faults = sim, faults
        self.rng = np.random.default_rng(seed)
        self.number = 0
        self._renderer: Renderer | None = None
        self.noise = RenderNoise(sim.depth_noise_per_m, sim.color_noise, sim.rim_cos,
                                 sim.noise_bank)
        self.floor = FloorTracker(gates.floor, camera.mounting)  # the model's floor fit
        self._grid = sample_grid(camera.width, camera.height, gates.floor)
        self._in_flight: deque[tuple[float, Frame | Observation]] = deque()
        self.delivered = 0  # frames (or model observations) that reached the controller

    def mounting(self, rounded: bool = False) -> Mounting:
        """Where the camera really is now: configured, off by the run's error, pitched by braking.

        Where the camera really is now: the configured mounting, off by the run's mounting
        error, pitched by the chassis (``rounded`` to PITCH_STEP_RAD for the renderer).
        """
        m, f = self.camera.mounting, self.faults
        if f is None or f.ideal:
            return m
        pitch = m.pitch_rad + f.mount_error[0] + self.world.chassis_pitch
        if rounded:
            pitch = m.pitch_rad + round((pitch - m.pitch_rad) / PITCH_STEP_RAD) * PITCH_STEP_RAD
        return dataclasses.replace(m, pitch_rad=pitch, roll_rad=m.roll_rad + f.mount_error[1],
                                   height_m=m.height_m + f.mount_error[2])

    def _deliver(self, item: Frame | Observation | None) -> Frame | Observation | None:
        """What reaches the controller this tick: the newest item whose latency has passed.

        What reaches the controller this tick: the newest item whose latency has passed
        (older ones it overtook are dropped, as the robot's feed keeps only the newest).
        """
        if self.faults is None or self.faults.ideal or self.faults.p.camera_latency_max_s <= 0:
            self.delivered += item is not None
            return item
        now = self.world.time
        if item is not None:
            self._in_flight.append((self.faults.delivery(now), item))
        out = None
        while self._in_flight and self._in_flight[0][0] <= now + 1e-9:
            out = self._in_flight.popleft()[1]
        self.delivered += out is not None
        return out

    def scene(self) -> list[SceneBall]:
        """What there is to be seen this frame: balls on the floor, green balls, distractors.

        What is there to be seen this frame: the balls on the floor and the green ones
        (less those the detector misses this frame), and the things over the walls.
        """
        w, f = self.world, self.faults
        out = [SceneBall(b.x, b.y, b.color) for b in w.balls if b.state == "floor"]
        out += [SceneBall(x, y, "green") for x, y in w.scenario.green]
        if f is None or f.ideal:
            return out
        out = [b for b in out if not f.missed()]
        return out + [SceneBall(d.x, d.y, d.color, d.z, d.radius) for d in f.distractors]

    def comes(self) -> bool:
        """Whether this tick's frame comes at all (drops and stalls)."""
        return self.faults is None or self.faults.frame_comes(self.world.time,
                                                               1.0 / self.camera.fps)

    def frame(self) -> Frame | None:
        """The rendered frame that reaches the controller now, or None.

        The frame that reaches the controller now (rendered at its capture); None when
        none does (a drop, a stall, or still in flight).
        """
        frame = self._capture() if self.comes() else None
        out = self._deliver(frame)
        assert out is None or isinstance(out, Frame)
        return out

    def _capture(self) -> Frame:
        """Render what the camera sees now, from where it really is."""
        if self._renderer is None:  # built on first use: the model mode never needs it
            scenario = self.world.scenario
            self._renderer = Renderer(self.camera.intrinsics, self.camera.mounting,
                                      (scenario.length, scenario.width), self.sim.wall_height_m,
                                      BALL_RADIUS_M, self.camera.depth_scale_m, self.noise,
                                      seed=scenario.seed)
        mount = self.mounting(rounded=True)
        scene = self.scene()
        x, y, yaw = self.world.pose
        color, depth = self._renderer.render((x, y, yaw), scene, self.rng, mount)
        self._blur(color, scene, mount)
        self._paint_false_blobs(color)
        return Frame(color=color, depth=depth, intrinsics=self.camera.intrinsics,
                     depth_scale_m=self.camera.depth_scale_m, stamp=self.world.time,
                     number=self._next_number())

    def _pose_before(self, dt: float) -> tuple[float, float, float]:
        """The true pose ``dt`` before now (within the last step), interpolated."""
        path = self.world.path
        if len(path) < 2:
            x, y, yaw = self.world.pose
            return (x, y, yaw)
        (t0, *p0), (t1, *p1) = path[-2], path[-1]
        a = 1.0 if t1 <= t0 else min(1.0, dt / (t1 - t0))
        return (p1[0] + a * (p0[0] - p1[0]), p1[1] + a * (p0[1] - p1[1]),
                p1[2] + a * (p0[2] - p1[2]))

    def _blur(self, color: np.ndarray, scene: list[SceneBall], mount: Mounting) -> None:
        """Motion blur: each ball's image smears along its motion over the exposure.

        Motion blur: each ball's image smears along the way it moved in the image over the
        exposure (the floor and walls are plain, so only the balls show it).
        """
        f = self.faults
        if f is None or f.ideal or f.p.exposure_s <= 0:
            return
        intr, h, w = self.camera.intrinsics, color.shape[0], color.shape[1]
        poses = (tuple(self.world.pose), self._pose_before(f.p.exposure_s))
        for ball in scene:
            radius = BALL_RADIUS_M if ball.radius is None else ball.radius
            height = radius if ball.z is None else ball.z
            pts = []
            for x, y, yaw in poses:
                bx, by = to_frame((ball.x, ball.y), (x, y), yaw)
                pts.append(robot_to_camera(np.array([[bx, by, height]]), mount)[0])
            if min(p[2] for p in pts) <= max(radius, 0.2):
                continue
            (u0, v0), (u1, v1) = project(intr, np.array(pts))
            du, dv = u1 - u0, v1 - v0
            length = math.hypot(du, dv)
            half = intr.fx * radius / pts[0][2] * 1.6
            if length < 1.0 or not (-half < u0 < w + half and -half < v0 < h + half):
                continue
            reach = int(math.ceil(length)) + 1
            kernel = np.zeros((2 * reach + 1, 2 * reach + 1), np.float32)
            cv2.line(kernel, (reach, reach), (int(round(reach - du)), int(round(reach - dv))),
                     1.0, 1, cv2.LINE_AA)
            kernel /= kernel.sum()
            half += reach
            u_lo, u_hi = max(0, int(u0 - half)), min(w, int(u0 + half) + 1)
            v_lo, v_hi = max(0, int(v0 - half)), min(h, int(v0 + half) + 1)
            if u_lo < u_hi and v_lo < v_hi:
                roi = color[v_lo:v_hi, u_lo:u_hi]
                roi[:] = cv2.filter2D(roi, -1, kernel, borderType=cv2.BORDER_REPLICATE)

    def _paint_false_blobs(self, color: np.ndarray) -> None:
        """Paints coloured specks and reflections on the floor, of any size.

        Coloured specks and reflections on the floor, of any size: through the real
        detector, which drops most of them (their size does not match their depth).
        """
        if self.faults is None:
            return
        h, w = color.shape[:2]
        rng = self.faults.rng
        for _ in range(self.faults.false_blob_count()):
            name = COLORS[int(rng.integers(3))]
            u, v = int(rng.uniform(0, w)), int(rng.uniform(h * 0.35, h))
            radius = int(rng.uniform(4, 30))
            bgr = hsv_to_bgr(BALL_HSV[name])
            cv2.circle(color, (u, v), radius, tuple(int(c) for c in bgr), -1)

    def _false_balls(self, intr: Intrinsics) -> list[tuple[str, float, float]]:
        """The perception model's false blobs, on the floor in view (robot frame, m).

        The perception model's false blobs: ones that passed the size check, somewhere on
        the floor in view (robot frame, m).
        """
        if self.faults is None:
            return []
        rng = self.faults.rng
        out = []
        for _ in range(self.faults.false_blob_count()):
            rx, bearing = float(rng.uniform(0.6, 4.0)), float(rng.uniform(-0.5, 0.5))
            out.append((COLORS[int(rng.integers(3))], rx,
                        rx * math.tan(bearing)))
        return out

    def _next_number(self) -> int:
        self.number += 1
        return self.number - 1

    def floor_points(self, mount: Mounting) -> np.ndarray:
        """The floor fit's grid as the depth camera would see it from ``mount``.

        The floor with depth noise; rays that leave the arena before the floor (walls) are
        left out.
        """
        intr, (u, v) = self.camera.intrinsics, self._grid
        rays = np.stack([(u - intr.cx) / intr.fx, (v - intr.cy) / intr.fy, np.ones(len(u))], 1)
        robot = rays @ camera_rotation(mount.pitch_rad, mount.roll_rad).T
        with np.errstate(divide="ignore"):
            z = np.where(robot[:, 2] < 0, -mount.height_m / robot[:, 2], np.inf)
        fx = mount.forward_m + z * robot[:, 0]
        fy = mount.left_m + z * robot[:, 1]
        wx, wy = Pose2(*self.world.pose).apply((fx, fy))  # numpy arrays: all the grid at once
        scenario = self.world.scenario
        inside = (wx >= 0) & (wx <= scenario.length) & (np.abs(wy) <= scenario.width / 2)
        z = np.where(inside, z, np.inf)
        noisy = z + self.sim.depth_noise_per_m * np.where(np.isfinite(z), z * z, 0) * \
            self.rng.standard_normal(len(z))
        return grid_points(intr, u, v, noisy, self.gates.floor)

    def observe(self) -> Observation | None:
        """The perception model's Observation that reaches the controller now, or None.

        The perception model's Observation that reaches the controller now; None when
        none does (a drop, a stall, or still in flight).
        """
        obs = self._model() if self.comes() else None
        out = self._deliver(obs)
        assert out is None or isinstance(out, Observation)
        return out

    def _model(self) -> Observation:
        """The perception model's view: who is in view, who hides whom, with sensor-like noise.

        Seen from where the camera really is and placed on the floor the detector would fit.
        """
        mount = self.mounting()
        floor = self.floor.update(self.floor_points(mount)) if self.floor.due() else \
            self.floor.estimate
        scene = self.scene()
        noise = self.rng.standard_normal((len(scene), 3)).tolist()
        kept = self._unoccluded(self._projected(scene, mount, noise))
        found, hidden_index = self._placed(kept, floor.mounting(self.camera.mounting))
        for color, fx_, fy_ in self._false_balls(self.camera.intrinsics):
            found[color].append(Ball(fx_, fy_, math.hypot(fx_, fy_), 10.0))
            found[color].sort(key=lambda b: b.range)
            if color == "blue" and hidden_index is not None:  # keep pointing at its ball
                hidden_index = None
        return Observation(stamp=self.world.time, blue=tuple(found["blue"]),
                           red=tuple(found["red"]), green=tuple(found["green"]),
                           blue_hidden_behind=hidden_index, frame=self._next_number(),
                           floor=floor)

    def _projected(self, scene: list[SceneBall], mount: Mounting,
                   noise: list[list[float]]) -> list[list]:
        """Each ball wholly in the image, nearest first.

        Each as [range, colour, u, v, image radius, optical centre, hides a blue ball,
        noise].
        """
        intr = self.camera.intrinsics
        x, y, yaw = self.world.pose
        cy, sy = math.cos(yaw), math.sin(yaw)
        # robot → optical, as plain floats: a handful of balls per tick
        rot = camera_rotation(mount.pitch_rad, mount.roll_rad).tolist()
        off = (mount.forward_m, mount.left_m, mount.height_m)
        seen: list[list] = []
        for ball, n in zip(scene, noise, strict=True):
            dx, dy = ball.x - x, ball.y - y
            radius = BALL_RADIUS_M if ball.radius is None else ball.radius
            height = radius if ball.z is None else ball.z
            p = (cy * dx + sy * dy - off[0], -sy * dx + cy * dy - off[1], height - off[2])
            c = [rot[0][i] * p[0] + rot[1][i] * p[1] + rot[2][i] * p[2] for i in range(3)]
            if c[2] <= radius:
                continue
            u, v = intr.fx * c[0] / c[2] + intr.cx, intr.fy * c[1] / c[2] + intr.cy
            dist = math.sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2])
            cos_t = c[2] / dist
            r = intr.fx * math.tan(math.asin(min(1.0, radius / dist))) / (cos_t * cos_t)
            if not (r <= u < intr.width - r and r <= v < intr.height - r):
                continue  # a ball cut by the image border fails the detector's size check
            seen.append([dist, ball.color, u, v, r, c, False, n])
        seen.sort(key=lambda t: t[0])
        return seen

    def _unoccluded(self, seen: list[list]) -> list[list]:
        """The balls not hidden behind, or merged into, a nearer one.

        A blue ball that merged into a nearer blue one marks it (two in line).
        """
        kept: list[list] = []
        for item in seen:
            _, color, u, v, r = item[:5]
            hidden = False
            for near in kept:
                d = math.hypot(u - near[2], v - near[3])
                if d < near[4]:
                    hidden = True  # its centre is behind a nearer ball
                elif d < near[4] + r and near[1] == color:
                    hidden = True  # merged into the nearer blob of the same colour
                    ratio = (d + near[4] + r) / (2 * near[4])
                    near[6] = near[6] or (color == "blue" and ratio > self.gates.hidden_ratio)
            if not hidden:
                kept.append(item)
        return kept

    def _placed(self, kept: list[list], believed: Mounting
                ) -> tuple[dict[str, list[Ball]], int | None]:
        """The balls the detector's gates pass, placed by the believed mounting.

        Also the index of a blue ball that hides another, or None.
        """
        intr, g = self.camera.intrinsics, self.gates
        centres, names, twos, radii = [], [], [], []
        for dist, color, u, v, r, c, two, n in kept:
            depth = c[2] - BALL_RADIUS_M * c[2] / dist  # optical depth of the nearest surface
            if not g.min_range_m <= depth <= g.max_range_m:
                continue
            if color == "blue" and depth < g.blue_min_range_m:
                continue
            un = u + self.sim.model_pixel_noise * n[0]
            vn = v + self.sim.model_pixel_noise * n[1]
            zn = depth + self.sim.depth_noise_per_m * depth * depth * n[2] / max(1.0, r / 2)
            ray = ((un - intr.cx) / intr.fx, (vn - intr.cy) / intr.fy, 1.0)
            norm = math.sqrt(ray[0] ** 2 + ray[1] ** 2 + 1.0)
            centres.append([ray[i] * (zn + BALL_RADIUS_M / norm) for i in range(3)])
            names.append(color)
            twos.append(two)
            radii.append(r)
        found: dict[str, list[Ball]] = {"blue": [], "red": [], "green": []}
        hidden_index = None
        if not centres:
            return found, hidden_index
        robot_pts = camera_to_robot(np.array(centres), believed).tolist()
        for (rx, ry, rz), c, color, two, r in zip(robot_pts, centres, names, twos, radii,
                                                  strict=True):
            if abs(rz - BALL_RADIUS_M) > g.floor_tolerance_m:
                continue  # the detector's floor-plane check
            if two:
                hidden_index = len(found["blue"])
            dist = math.sqrt(sum(v * v for v in c))
            ex, ey = self.faults.range_noise(dist) if self.faults else (0.0, 0.0)
            found[color].append(Ball(rx + ex, ry + ey, dist, r))
        return found, hidden_index
