"""Pinhole RGB-D renderer of the arena: floor, walls and shaded balls, with sensor noise.

It is fast because it never ray-casts the whole image:
- for a fixed mounting the floor's depth per pixel never changes, so noisy floor depth and
  colour images are made once (a small bank, picked at random per frame);
- walls are vertical planes: in each image column the floor edge and the wall top are
  closed-form rows, and a wall's inverse depth is affine in the row, so only the band of
  rows that shows walls is computed;
- balls are small discs: each is ray-cast only inside its own bounding box, far to near,
  which also makes occlusion between balls exact.
Columns near a room corner use the wall whose floor edge they see first (a sub-pixel
approximation at the corner itself).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from corral.perception.frame import Intrinsics, Mounting
from corral.perception.geometry import Point, camera_rotation, to_frame

# HSV (OpenCV: H 0-180) of the lit side of each ball; shading scales V down to 60 %, which
# keeps every pixel inside the field thresholds (green's V must stay within 66-146).
BALL_HSV = {"blue": (110, 210, 230), "red": (177, 210, 225), "green": (68, 190, 140)}
FLOOR_BGR = (128, 138, 142)
WALL_BGR = (205, 208, 210)
SKY_BGR = (45, 45, 48)
SHADE_MIN = 0.6
LIGHT = np.array([0.3, 0.2, 0.93]) / np.linalg.norm([0.3, 0.2, 0.93])  # from above, robot frame


@dataclass(frozen=True)
class SceneBall:
    """A ball in the world frame, as the renderer needs it.

    One on the floor unless ``z`` (its centre's height) and ``radius`` say otherwise (things
    seen over the walls).
    """

    x: float
    y: float
    color: str
    z: float | None = None
    radius: float | None = None


@dataclass
class View:
    """The renderer's state for one camera mounting."""

    rot: np.ndarray  # optical → robot
    a: np.ndarray  # per column, the robot-frame ray at optical depth 1 ...
    b: np.ndarray  # ... plus yn times this
    cam: np.ndarray  # camera position, robot frame
    floor_z: np.ndarray  # optical depth of the floor per pixel (inf: no floor)
    floor_depth: dict[int, np.ndarray]  # noisy depth units, per noise bank entry


@dataclass(frozen=True)
class FlatPatch:
    """A flat coloured thing (paper, tape, a patch on a wall) in the world frame.

    Centre, unit normal, unit in-plane axis, half sizes along that axis and across it (m), disc
    or rectangle. It has no thickness: depth sees what is behind it.
    """

    centre: tuple[float, float, float]
    normal: tuple[float, float, float]
    axis: tuple[float, float, float]
    half_length: float
    half_width: float
    color: str
    disc: bool = True


@dataclass(frozen=True)
class RenderNoise:
    """Sensor noise: depth sigma = depth_coeff * z^2 (m), colour sigma in levels, rim width."""

    depth_coeff_per_m: float
    color_sigma: float
    rim_cos: float
    bank: int


def hsv_to_bgr(hsv: tuple[int, int, int]) -> np.ndarray:
    """An OpenCV HSV colour as a BGR pixel."""
    pixel = np.array([[list(hsv)]], np.uint8)
    return cv2.cvtColor(pixel, cv2.COLOR_HSV2BGR)[0, 0].astype(np.float32)


class Renderer:
    """Renders colour (BGR uint8) and depth (uint16 in depth units) for one camera."""

    def __init__(self, intr: Intrinsics, mount: Mounting, arena: tuple[float, float],
                 wall_height_m: float, ball_radius_m: float, depth_scale_m: float,
                 noise: RenderNoise, seed: int = 0) -> None:
        self.intr, self.mount = intr, mount
        self.length, self.width = arena
        self.wall_h, self.radius, self.scale = wall_height_m, ball_radius_m, depth_scale_m
        self.noise = noise
        h, w = intr.height, intr.width
        self.xn = ((np.arange(w) - intr.cx) / intr.fx).astype(np.float64)
        self.yn = ((np.arange(h) - intr.cy) / intr.fy).astype(np.float64)
        self._views: dict[Mounting, View] = {}
        nominal = self._view(mount)
        rng = np.random.default_rng(seed)
        nominal.floor_depth = {k: self._noisy_depth(nominal.floor_z, rng)
                               for k in range(noise.bank)}
        base = np.empty((h, w, 3), np.float32)
        base[:] = FLOOR_BGR
        self._floor_color = [self._noisy_color(base, rng) for _ in range(noise.bank)]
        self._color_noise = [rng.normal(0, noise.color_sigma, (h, w, 3)).astype(np.float32)
                             for _ in range(noise.bank)]
        self._unit_noise = [rng.standard_normal((h, w)).astype(np.float32)
                            for _ in range(noise.bank)]
        self._wall_color = [self._flat(WALL_BGR, n) for n in self._color_noise]
        self._depth_noise = [(noise.depth_coeff_per_m / depth_scale_m) * n
                             for n in self._unit_noise]
        self._z, self._tmp = np.empty((h, w), np.float32), np.empty((h, w), np.float32)
        self._beyond, self._wall = np.empty((h, w), bool), np.empty((h, w), bool)
        self._rows_v = np.arange(h, dtype=np.float32)[:, None]
        self._xn32, self._yn32 = self.xn.astype(np.float32), self.yn.astype(np.float32)
        self._aa = self._xn32[None, :] ** 2 + self._yn32[:, None] ** 2 + 1  # |ray|² per pixel
        self._sqrt_aa = np.sqrt(self._aa)
        self._shade_lut = {c: np.array([bgr * (SHADE_MIN + (1 - SHADE_MIN) * i / 63)
                                        for i in range(64)], np.float32)
                           for c, bgr in ((c, hsv_to_bgr(hsv)) for c, hsv in BALL_HSV.items())}
        self._flat_bgr = {c: hsv_to_bgr(hsv) for c, hsv in BALL_HSV.items()}
        self._sky_color = [self._flat(SKY_BGR, n) for n in self._color_noise]

    MAX_VIEWS = 16  # mountings kept (the chassis pitches through a dozen or two a run)

    def _view(self, mount: Mounting) -> View:
        """What depends on the camera's mounting: its rays and its floor's depth."""
        view = self._views.get(mount)
        if view is not None:
            return view
        if len(self._views) >= self.MAX_VIEWS:  # keep the nominal one, drop the oldest other
            del self._views[next(k for k in self._views if k != self.mount)]
        w = self.intr.width
        rot = camera_rotation(mount.pitch_rad, mount.roll_rad)
        # robot-frame ray per pixel for optical depth 1: d = a[u] + yn[v] * b
        a = np.stack([self.xn, np.zeros(w), np.ones(w)], axis=1) @ rot.T  # (w, 3)
        b = rot @ np.array([0.0, 1.0, 0.0])
        dz = a[None, :, 2] + self.yn[:, None] * b[2]
        with np.errstate(divide="ignore"):
            floor_z = np.where(dz < 0, -mount.height_m / dz, np.inf).astype(np.float32)
        view = View(rot, a, b, np.array([mount.forward_m, mount.left_m, mount.height_m]),
                    floor_z, {})
        self._views[mount] = view
        return view

    def _floor_depth(self, view: View, k: int) -> np.ndarray:
        """The noisy floor depth of bank entry ``k`` for this view."""
        depth = view.floor_depth.get(k)
        if depth is None:
            z = np.where(np.isfinite(view.floor_z), view.floor_z, 0)
            units = z / self.scale + z * z * self._depth_noise[k]
            depth = np.clip(units, 0, 65535).astype(np.uint16)
            view.floor_depth[k] = depth
        return depth

    def _noisy_depth(self, z: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        sigma = self.noise.depth_coeff_per_m * np.square(np.where(np.isfinite(z), z, 0))
        noisy = z + sigma * rng.standard_normal(z.shape)
        units = np.where(np.isfinite(noisy), noisy / self.scale, 0)
        return np.clip(units, 0, 65535).astype(np.uint16)

    @staticmethod
    def _flat(bgr: tuple[int, int, int], noise: np.ndarray) -> np.ndarray:
        return np.clip(np.asarray(bgr, np.float32) + noise, 0, 255).astype(np.uint8)

    def _noisy_color(self, base: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        noisy = base + rng.normal(0, self.noise.color_sigma, base.shape)
        return np.clip(noisy, 0, 255).astype(np.uint8)

    def render(self, pose: tuple[float, float, float], balls: Sequence[SceneBall],
               rng: np.random.Generator, mount: Mounting | None = None,
               flats: Sequence[FlatPatch] = ()) -> tuple[np.ndarray, np.ndarray]:
        """Colour and depth seen from the robot at a world pose, by a camera with ``mount``.

        Colour and depth seen from the robot at world pose (x, y, yaw), by a camera with
        ``mount`` (default: the renderer's own mounting).
        """
        view = self._view(self.mount if mount is None else mount)
        k = int(rng.integers(self.noise.bank))
        depth = self._floor_depth(view, k).copy()
        color = self._floor_color[k].copy()
        self._draw_walls(view, pose, depth, color, k)
        for patch in flats:
            self._draw_flat(view, pose, patch, depth, color, k)
        self._draw_balls(view, pose, balls, depth, color, rng, k)
        return color, depth

    def _draw_flat(self, view: View, pose: tuple[float, float, float], patch: FlatPatch,
                   depth: np.ndarray, color: np.ndarray, k: int) -> None:
        """Draws a flat patch where it lies in front of what is drawn.

        A flat patch: rays meet its plane; in front of what is drawn, it is painted (and its
        depth is the plane's).
        """
        x, y, yaw = pose

        def robot(v: tuple[float, float, float], origin: Point = (0.0, 0.0)) -> np.ndarray:
            return np.array([*to_frame((v[0], v[1]), origin, yaw), v[2]])
        centre = robot(patch.centre, (x, y)) - view.cam
        n, ax = robot(patch.normal), robot(patch.axis)
        across = np.cross(n, ax)
        o, no, ao, xo = (view.rot.T @ v for v in (centre, n, ax, across))  # optical frame
        corners = [o + i * patch.half_length * ao + j * patch.half_width * xo
                   for i in (-1, 1) for j in (-1, 1)]
        if min(q[2] for q in corners) <= 0.05:
            return
        intr = self.intr
        us = [intr.fx * q[0] / q[2] + intr.cx for q in corners]
        vs = [intr.fy * q[1] / q[2] + intr.cy for q in corners]
        h, w = depth.shape
        u_lo, u_hi = max(0, int(min(us)) - 1), min(w, int(max(us)) + 2)
        v_lo, v_hi = max(0, int(min(vs)) - 1), min(h, int(max(vs)) + 2)
        if u_lo >= u_hi or v_lo >= v_hi:
            return
        xn, yn = self.xn[None, u_lo:u_hi], self.yn[v_lo:v_hi, None]
        facing = xn * no[0] + yn * no[1] + no[2]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = float(o @ no) / facing  # optical depth where the ray meets the plane
        hit_x, hit_y = xn * t - o[0], yn * t - o[1]
        along = hit_x * ao[0] + hit_y * ao[1] + (t - o[2]) * ao[2]
        side = hit_x * xo[0] + hit_y * xo[1] + (t - o[2]) * xo[2]
        if patch.disc:
            inside = (along / patch.half_length) ** 2 + (side / patch.half_width) ** 2 <= 1
        else:
            inside = (np.abs(along) <= patch.half_length) & (np.abs(side) <= patch.half_width)
        sub = (slice(v_lo, v_hi), slice(u_lo, u_hi))
        drawn = depth[sub].astype(np.float64) * self.scale
        inside &= (t > 0) & ((drawn == 0) | (t <= drawn + 0.005))
        paint = np.clip(self._flat_bgr[patch.color] * 0.85 + self._color_noise[k][sub], 0, 255)
        color[sub] = np.where(inside[..., None], paint.astype(np.uint8), color[sub])
        units = np.clip(t * (1 / self.scale + t * self._depth_noise[k][sub]), 0, 65535)
        depth[sub] = np.where(inside, units.astype(np.uint16), depth[sub])

    def _walls_robot_frame(self, pose: tuple[float, float, float]) -> list[tuple[np.ndarray,
                                                                                float]]:
        """Each wall as (inward normal n, offset c) in the robot frame: inside iff n·p ≥ c."""
        x, y, yaw = pose
        walls = [((1.0, 0.0), 0.0), ((-1.0, 0.0), -self.length),
                 ((0.0, 1.0), -self.width / 2), ((0.0, -1.0), -self.width / 2)]
        c, s = math.cos(yaw), math.sin(yaw)
        out = []
        for (nx, ny), off in walls:
            n = np.array([c * nx + s * ny, -s * nx + c * ny, 0.0])
            out.append((n, off - (nx * x + ny * y)))
        return out

    @staticmethod
    def _edge_yn(view: View, n: np.ndarray, s: float, height: float) -> np.ndarray:
        """Per column, the normalised row where rays meet the wall plane at ``height``."""
        na, nb = view.a @ n, float(view.b @ n)
        dh = height - view.cam[2]
        with np.errstate(divide="ignore", invalid="ignore"):
            return (dh * na + s * view.a[:, 2]) / (-s * view.b[2] - dh * nb)

    def _draw_walls(self, view: View, pose: tuple[float, float, float], depth: np.ndarray,
                    color: np.ndarray, k: int) -> None:
        h, w = depth.shape
        fy, cy = self.intr.fy, self.intr.cy
        walls = self._walls_robot_frame(pose)
        lows = np.full((len(walls), w), -np.inf)
        for j, (n, c) in enumerate(walls):
            s = float(n @ view.cam) - c  # camera's distance inside this wall
            slope = float(view.b @ n) - s / view.cam[2] * view.b[2]
            if slope > 0:  # rays in this column leave the floor through this wall
                lows[j] = self._edge_yn(view, n, s, 0.0)
        j_star = np.argmax(lows, axis=0)
        floor_top = np.ceil(cy + fy * lows[j_star, np.arange(w)])  # first floor row
        floor_top = np.clip(np.nan_to_num(floor_top, nan=0, neginf=0, posinf=h), 0, h)
        band = int(floor_top.max())
        if band <= 0:
            return
        top = np.full(w, np.nan)
        na, nb = np.zeros(w), np.zeros(w)  # per column: 1/z = na + yn * nb on the seen wall
        for j, (n, c) in enumerate(walls):
            cols = j_star == j
            if cols.any():
                s = float(n @ view.cam) - c
                top[cols] = cy + fy * self._edge_yn(view, n, s, self.wall_h)[cols]
                na[cols] = -(view.a[cols] @ n) / s
                nb[cols] = -float(view.b @ n) / s
        # In preallocated buffers: a frame that faces a wall is mostly band. The wall's depth
        # is smooth (1/z is affine), so it is computed on every other row and column and
        # widened; the wall and sky masks stay at full resolution.
        half = (band + 1) // 2
        z, tmp = self._z[:half, : w // 2], self._tmp[:half, : w // 2]
        np.multiply(self._yn32[:band:2, None], nb[::2].astype(np.float32)[None, :], out=z)
        np.add(z, na[::2].astype(np.float32)[None, :], out=z)  # 1/z, affine in the row
        np.fmax(z, 1e-6, out=z)  # fmax: a NaN column (no wall) becomes far, not garbage
        np.divide(1.0, z, out=z)
        np.multiply(z, self._depth_noise[k][:band:2, ::2], out=tmp)  # sigma = c z^2
        tmp += 1.0 / self.scale
        z *= tmp
        np.minimum(z, 65535, out=z)
        units = cv2.resize(z.astype(np.uint16), (w, 2 * half),
                           interpolation=cv2.INTER_NEAREST)[:band]
        beyond, wall = self._beyond[:band], self._wall[:band]
        np.less(self._rows_v[:band], floor_top.astype(np.float32)[None, :], out=beyond)
        np.greater_equal(self._rows_v[:band], np.nan_to_num(top, nan=h).astype(np.float32)[None, :],
                         out=wall)
        np.logical_and(wall, beyond, out=wall)
        units *= wall
        beyond8, wall8 = beyond.view(np.uint8), wall.view(np.uint8)
        cv2.copyTo(units, beyond8, depth[:band])
        cv2.copyTo(self._sky_color[k][:band], beyond8, color[:band])
        cv2.copyTo(self._wall_color[k][:band], wall8, color[:band])

    def _draw_balls(self, view: View, pose: tuple[float, float, float],
                    balls: Sequence[SceneBall],
                    depth: np.ndarray, color: np.ndarray, rng: np.random.Generator,
                    k: int) -> None:
        """Draws ray-sphere hits in the optical frame, a few passes of each ball's box.

        Ray-sphere hits in the optical frame, where a ray is (xn, yn, 1): every term is an
        outer sum of a column part and a row part, so each ball costs a few passes of its box.
        """
        x, y, yaw = pose
        c, s = math.cos(yaw), math.sin(yaw)
        light = view.rot.T @ LIGHT  # optical frame
        visible = []
        for ball in balls:
            r = self.radius if ball.radius is None else ball.radius
            dx, dy = ball.x - x, ball.y - y
            height = r if ball.z is None else ball.z
            centre = np.array([c * dx + s * dy, -s * dx + c * dy, height]) - view.cam
            o = view.rot.T @ centre  # optical frame
            if o[2] > 2 * r:
                visible.append((float(o @ o), o, ball.color, r))
        h, w = depth.shape
        intr = self.intr
        for dist2, o, name, r in sorted(visible, key=lambda t: -t[0]):
            u0, v0 = intr.fx * o[0] / o[2] + intr.cx, intr.fy * o[1] / o[2] + intr.cy
            dist = math.sqrt(dist2)
            cos2 = (o[2] / dist) ** 2  # the disc stretches radially by 1/cos² off-axis
            half = intr.fx * r / math.sqrt(max(dist2 - r * r, 1e-9)) / cos2 + 3
            u_lo, u_hi = max(0, int(u0 - half)), min(w, int(u0 + half) + 2)
            v_lo, v_hi = max(0, int(v0 - half)), min(h, int(v0 + half) + 2)
            if u_lo >= u_hi or v_lo >= v_hi:
                continue
            sub = (slice(v_lo, v_hi), slice(u_lo, u_hi))
            xn, yn = self._xn32[None, u_lo:u_hi], self._yn32[v_lo:v_hi, None]
            aa = self._aa[sub]
            bb = (xn * o[0] + o[2]) + yn * o[1]
            disc = bb * bb - aa * (dist2 - r * r)
            hit = disc > 0
            if not hit.any():
                continue
            root = np.sqrt(np.maximum(disc, 0))
            t = (bb - root) / aa  # optical depth of the front surface
            ray_l = (xn * light[0] + light[2]) + yn * light[1]
            lit = np.clip((t * ray_l - float(o @ light)) / r, 0, 1)
            shade = (lit * 63).astype(np.uint8)  # 64 shades from a table per colour
            shaded = np.clip(self._shade_lut[name][shade] + self._color_noise[k][sub], 0, 255
                             ).astype(np.uint8)
            color[sub] = np.where(hit[..., None], shaded, color[sub])
            facing = root / (r * self._sqrt_aa[sub])  # cos between the ray and the normal
            units = (t * (1 / self.scale + t * self._depth_noise[k][sub])).astype(np.uint16)
            units[facing < self.noise.rim_cos] = 0
            depth[sub] = np.where(hit, units, depth[sub])
