"""How the simulated robot errs, drawn once per run from its seed (sim.worlds).

Drive: gains per axis around 1, slip noise per step, a slow yaw drift while moving, a
command latency on top of the wheels' response and a dead band of small commands.
Camera: frames that do not come (drops and stalls), balls not detected, extra position
noise growing with range, false blobs on the floor and coloured things outside the arena
seen over the walls. Contact: a brushed ball rolls on; the roller refuses some balls it
meets (more when met fast or off its middle) and knocks them back out; the lift and the
roller take time to move; balls knock each other; released balls leave one by one, and
one may bounce back out of the basket. The camera as mounted: its pitch,
roll and height off the configured ones (the controller is told only the configured
mounting), the chassis pitching with acceleration, frames that reach the controller late
(stamped at capture) and, in render mode, motion blur over the exposure. The ideal profile
draws nothing and changes nothing, so today's world stays reproducible to the bit.
"""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from corral.sim.config import WorldProfile
from corral.transport.codec import STOP, MotionCommand

DISTRACTOR_COLORS = ("red", "blue", "green")


@dataclass(frozen=True)
class Distractor:
    """A coloured ball-like thing outside the arena (world frame, m), above the wall."""

    x: float
    y: float
    z: float
    radius: float
    color: str


class Faults:
    """The run's faults, drawn from its seed, asked for step by step."""
    def __init__(self, p: WorldProfile, seed: int, arena: tuple[float, float],
                 wall_height_m: float) -> None:
        self.p = p
        self.ideal = p == dataclasses.replace(
            WorldProfile(*(0 for _ in range(len(p.__dataclass_fields__)))), gain_bias=1.0,
            gain_forward=1.0, gain_lateral=1.0, gain_turn=1.0)
        rng = np.random.default_rng([seed, 7])  # apart from the camera's own noise
        self.rng = rng
        axes = (p.gain_forward, p.gain_lateral, p.gain_turn)
        self.gains = tuple(float(g) * p.gain_bias * axis for g, axis in zip(
            1.0 + rng.uniform(-p.gain_spread, p.gain_spread, 3), axes, strict=True))
        self.drift = math.radians(float(rng.uniform(-p.yaw_drift_deg_s, p.yaw_drift_deg_s)))
        self.latency_s = float(rng.uniform(0.0, p.latency_max_s))
        self._pending: deque[tuple[float, MotionCommand]] = deque()
        self._held = STOP
        self._stall_until = -1.0
        length, width = arena
        self.distractors = tuple(self._distractor(length, width, wall_height_m)
                                 for _ in range(p.distractors))
        camera = np.random.default_rng([seed, 11])  # apart, so the faults above stay as drawn
        self.camera_rng = camera
        self.mount_error = (
            math.radians(float(camera.uniform(-1, 1)) * p.mount_pitch_deg
                         + p.mount_pitch_offset_deg),
            math.radians(float(camera.uniform(-1, 1)) * p.mount_roll_deg
                         + p.mount_roll_offset_deg),
            float(camera.uniform(-1, 1)) * p.mount_height_m + p.mount_height_offset_m)
        self.camera_latency_s = float(camera.uniform(p.camera_latency_min_s,
                                                     p.camera_latency_max_s))
        self._last_delivery = -math.inf
        self.contact_rng = np.random.default_rng([seed, 23])  # apart: the draws above stay

    # -- contacts ----------------------------------------------------------------------
    def refuses(self, meet_mps: float, off: float) -> bool:
        """True when the roller refuses a ball met at ``meet_mps``, ``off`` of its half width.

        The chance grows past ``refuse_above_mps`` with the speed, and with the offset
        squared toward the mouth's edge, from ``refuse_slow`` met slowly and centred.
        """
        p = self.p
        chance = p.refuse_slow + p.refuse_per_mps * max(0.0, meet_mps - p.refuse_above_mps) + \
            p.refuse_edge * min(1.0, off) ** 2
        return chance > 0 and self.contact_rng.random() < chance

    def spills(self) -> bool:
        """True when a ball let go at the basket bounces back onto the floor."""
        return self.p.release_spill > 0 and self.contact_rng.random() < self.p.release_spill

    def delivery(self, captured: float) -> float:
        """When a frame captured at ``captured`` reaches the controller.

        The run's latency, give or take the jitter (frames keep their order).
        """
        p = self.p
        if self.ideal or p.camera_latency_max_s <= 0:
            return captured
        jitter = p.camera_latency_jitter_s
        late = max(0.0, self.camera_latency_s + float(self.camera_rng.uniform(-jitter,
                                                                              jitter)))
        self._last_delivery = max(self._last_delivery, captured + late)
        return self._last_delivery

    def chassis_pitch(self, forward_accel: float) -> float:
        """How far the chassis pitches the camera down (rad) at this forward acceleration."""
        return -math.radians(self.p.chassis_pitch_deg_per_mps2) * forward_accel

    def _distractor(self, length: float, width: float, wall_h: float) -> Distractor:
        rng = self.rng
        side = int(rng.integers(3))  # beyond the far wall or either side wall
        out = float(rng.uniform(0.3, 2.0))
        if side == 0:
            x, y = length + out, float(rng.uniform(-width / 2 - 1, width / 2 + 1))
        else:
            x, y = float(rng.uniform(0.5, length)), (1 if side == 1 else -1) * (width / 2 + out)
        radius = float(rng.uniform(0.03, 0.12))
        z = wall_h + radius + float(rng.uniform(0.05, 0.8))
        return Distractor(x, y, z, radius, DISTRACTOR_COLORS[int(rng.integers(3))])

    # -- drive -------------------------------------------------------------------------
    def command(self, cmd: MotionCommand, now: float) -> MotionCommand:
        """The command the wheels act on now: the one sent ``latency_s`` ago, less the dead band."""
        if self.ideal:
            return cmd
        self._pending.append((now, cmd))
        while self._pending and self._pending[0][0] <= now - self.latency_s + 1e-9:
            self._held = self._pending.popleft()[1]
        db = self.p.dead_band

        def band(v: float) -> float:
            return 0.0 if abs(v) < db else v
        held = self._held
        return MotionCommand(band(held.forward), band(held.left), band(held.turn), held.roller,
                             held.lift)

    def velocity(self, target: tuple[float, float, float]) -> tuple[float, float, float]:
        """Commanded body velocities as the wheels really give them."""
        if self.ideal:
            return target
        slip = self.rng.normal(0.0, self.p.slip, 3) if self.p.slip > 0 else np.zeros(3)
        moving = any(abs(v) > 1e-9 for v in target)
        out = [t * g * (1.0 + float(e)) for t, g, e in zip(target, self.gains, slip,
                                                           strict=True)]
        if moving:
            out[2] += self.drift
        return (out[0], out[1], out[2])

    # -- camera ------------------------------------------------------------------------
    def frame_comes(self, now: float, dt: float) -> bool:
        """False when this frame (``dt`` after the last) is dropped or the camera stalls."""
        if self.ideal:
            return True
        p, rng = self.p, self.rng
        if now < self._stall_until:
            return False
        if p.stalls_per_min > 0 and rng.random() < p.stalls_per_min / 60.0 * dt:
            self._stall_until = now + float(rng.uniform(0.05, p.stall_max_s))
            return False
        return not (p.frame_drop > 0 and rng.random() < p.frame_drop)

    def missed(self) -> bool:
        """True when the detector misses a ball this frame."""
        return not self.ideal and self.p.miss > 0 and self.rng.random() < self.p.miss

    def false_blob_count(self) -> int:
        """How many false blobs this frame shows."""
        if self.ideal or self.p.false_blobs <= 0:
            return 0
        return int(self.rng.poisson(self.p.false_blobs))

    def range_noise(self, rng_m: float) -> tuple[float, float]:
        """Extra position noise (x, y) for a ball at range ``rng_m``, m."""
        if self.ideal or self.p.range_noise_per_m <= 0:
            return (0.0, 0.0)
        sigma = self.p.range_noise_per_m * rng_m
        return (float(self.rng.normal(0, sigma)), float(self.rng.normal(0, sigma)))


def delivered(latency_s: float, jitter_s: float, drop: float, fps: float,
              u_drop: np.ndarray, u_jitter: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The frames of a whole run as the simulator delivers them: (which arrive, their age, s).

    What :meth:`Faults.frame_comes` (drops only, no stalls), :meth:`Faults.delivery` and the
    camera's feed (the newest frame arrived by a tick wins) do frame by frame, at once:
    frames captured at each tick ``1 / fps`` apart, ``u_drop`` and ``u_jitter`` the
    uniforms of [0, 1) drawn for each. ``corral fit-world`` asks it which latency, jitter
    and drop make a log's arrivals.
    """
    dt = 1.0 / fps
    k = np.arange(len(u_drop))
    came = u_drop >= drop
    due = k * dt + np.maximum(0.0, latency_s + jitter_s * (2.0 * u_jitter - 1.0))
    due = np.maximum.accumulate(np.where(came, due, -np.inf))  # frames keep their order
    tick = np.ceil(due / dt - 1e-6)  # the first tick at or after it arrives
    idx = np.flatnonzero(came)
    last = np.ones(len(idx), dtype=bool)
    last[:-1] = tick[idx[1:]] != tick[idx[:-1]]  # overtaken in its tick: never seen
    arrived = idx[last]
    return arrived, tick[arrived] * dt - arrived * dt
