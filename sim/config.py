"""Settings of the embedded world (config key ``sim``)."""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Literal

import numpy as np


@dataclass(frozen=True)
class WorldProfile:
    """How the simulated robot and its camera err (one of ``sim.worlds``).

    Every draw is seeded by the run's seed, so a run repeats to the bit; all zeros is the ideal
    world.
    """

    gain_bias: float = field(metadata={"range": (0.1, 3.0)})
    gain_spread: float = field(metadata={"range": (0.0, 0.9)})
    slip: float = field(metadata={"range": (0.0, 1.0)})
    yaw_drift_deg_s: float = field(metadata={"range": (0.0, 90.0)})
    latency_max_s: float = field(metadata={"range": (0.0, 2.0)})
    dead_band: float = field(metadata={"range": (0.0, 0.5)})
    range_noise_per_m: float = field(metadata={"range": (0.0, 1.0)})
    miss: float = field(metadata={"range": (0.0, 1.0)})
    false_blobs: float = field(metadata={"range": (0.0, 10.0)})
    distractors: int = field(metadata={"range": (0, 50)})
    frame_drop: float = field(metadata={"range": (0.0, 1.0)})
    stalls_per_min: float = field(metadata={"range": (0.0, 600.0)})
    stall_max_s: float = field(metadata={"range": (0.0, 10.0)})
    roll: float = field(metadata={"range": (0.0, 10.0)})
    mount_pitch_deg: float = field(metadata={"range": (0.0, 20.0)})
    mount_roll_deg: float = field(metadata={"range": (0.0, 20.0)})
    mount_height_m: float = field(metadata={"range": (0.0, 0.2)})
    chassis_pitch_deg_per_mps2: float = field(metadata={"range": (0.0, 5.0)})
    camera_latency_min_s: float = field(metadata={"range": (0.0, 1.0)})
    camera_latency_max_s: float = field(metadata={"range": (0.0, 1.0)})
    camera_latency_jitter_s: float = field(metadata={"range": (0.0, 0.5)})
    exposure_s: float = field(metadata={"range": (0.0, 0.1)})
    response_time_s: float = field(metadata={"range": (0.0, 2.0)})  # 0: sim.response_time_s
    gain_forward: float = field(default=1.0, metadata={"range": (0.1, 3.0)})
    gain_lateral: float = field(default=1.0, metadata={"range": (0.1, 3.0)})
    gain_turn: float = field(default=1.0, metadata={"range": (0.1, 3.0)})
    mount_pitch_offset_deg: float = field(default=0.0, metadata={"range": (-20.0, 20.0)})
    mount_roll_offset_deg: float = field(default=0.0, metadata={"range": (-20.0, 20.0)})
    mount_height_offset_m: float = field(default=0.0, metadata={"range": (-0.2, 0.2)})
    # contacts (#52): every one 0 is today's perfect roller and floor
    refuse_slow: float = field(default=0.0, metadata={"range": (0.0, 1.0)})
    refuse_above_mps: float = field(default=0.0, metadata={"range": (0.0, 5.0)})
    refuse_per_mps: float = field(default=0.0, metadata={"range": (0.0, 20.0)})
    refuse_edge: float = field(default=0.0, metadata={"range": (0.0, 1.0)})
    bounce: float = field(default=0.0, metadata={"range": (0.0, 1.0)})
    lift_travel_s: float = field(default=0.0, metadata={"range": (0.0, 5.0)})
    roller_travel_s: float = field(default=0.0, metadata={"range": (0.0, 5.0)})
    roll_time_s: float = field(default=0.0, metadata={"range": (0.0, 10.0)})
    roll_max_mps: float = field(default=0.0, metadata={"range": (0.0, 5.0)})
    knock: float = field(default=0.0, metadata={"range": (0.0, 1.0)})
    release_interval_s: float = field(default=0.0, metadata={"range": (0.0, 5.0)})
    release_spill: float = field(default=0.0, metadata={"range": (0.0, 1.0)})


@dataclass(frozen=True)
class WorldRange:
    """Config key ``sim.worlds.varied``: a family of robots, one drawn for each run.

    Every fault of a run's profile is drawn uniformly between ``low`` and ``high`` from the
    run's seed: the drive's bias, spread and response, the camera's latency and mounting,
    the misses and false blobs... Tuned against such a family, a controller meets a real
    robot as one more member of it, not as a stranger.
    """

    low: WorldProfile
    high: WorldProfile

    def draw(self, seed: int) -> WorldProfile:
        """The profile of the run with ``seed`` (the same every time)."""
        rng = np.random.default_rng([seed, 17])  # apart from every other draw of the run
        values: dict[str, float | int] = {}
        for f in fields(WorldProfile):
            low, high = getattr(self.low, f.name), getattr(self.high, f.name)
            values[f.name] = int(rng.integers(low, high + 1)) if f.type == "int" \
                else float(rng.uniform(low, high))
        # the latency's range as drawn must stay a range
        values["camera_latency_max_s"] = max(values["camera_latency_min_s"],
                                             values["camera_latency_max_s"])
        return WorldProfile(**values)  # type: ignore[arg-type]  # each drawn as its field's type


@dataclass(frozen=True)
class WorldProfiles:
    """Config key ``sim.worlds``: the faults of each world."""
    ideal: WorldProfile
    realistic: WorldProfile
    harsh: WorldProfile
    fitted: WorldProfile  # corral fit-world's overlay writes it
    varied: WorldRange


@dataclass(frozen=True)
class SimSettings:
    """The simulated robot, arena and sensors.

    Full-scale speeds are what a command of 1.0 gives. They default to 0.5 m/s and 90 °/s:
    the 2019 behaviours commanded 30-60 % of full scale, which puts the simulated robot at
    the 0.2-0.3 m/s and 30-50 °/s that let the best 2019 teams finish in 30-34 s.
    """

    perception: Literal["render", "model"]
    world: Literal["ideal", "realistic", "harsh", "fitted", "varied"]
    time_limit_s: float = field(metadata={"range": (1.0, 3600.0)})
    forward_full_mps: float = field(metadata={"range": (0.01, 5.0)})
    lateral_full_mps: float = field(metadata={"range": (0.01, 5.0)})
    turn_full_deg_s: float = field(metadata={"range": (1.0, 720.0)})
    response_time_s: float = field(metadata={"range": (0.0, 5.0)})
    body_length_m: float = field(metadata={"range": (0.05, 2.0)})
    body_width_m: float = field(metadata={"range": (0.05, 2.0)})
    mouth_width_m: float = field(metadata={"range": (0.02, 1.0)})
    mouth_depth_m: float = field(metadata={"range": (0.01, 0.5)})
    release_zone_m: float = field(metadata={"range": (0.05, 2.0)})
    wall_height_m: float = field(metadata={"range": (0.01, 2.0)})
    depth_noise_per_m: float = field(metadata={"range": (0.0, 0.1)})
    color_noise: float = field(metadata={"range": (0.0, 50.0)})
    rim_cos: float = field(metadata={"range": (0.0, 1.0)})
    noise_bank: int = field(metadata={"range": (1, 32)})
    model_pixel_noise: float = field(metadata={"range": (0.0, 10.0)})
    command_timeout_s: float = field(metadata={"range": (0.01, 60.0)})
    myrio_watchdog_s: float = field(metadata={"range": (0.0, 60.0)})
    miswiring: Literal["none", "forward_sign", "left_sign", "turn_sign", "forward_left",
                       "forward_turn", "left_turn"]
    worlds: WorldProfiles

    def profile_for(self, seed: int) -> WorldProfile:
        """The faults of the world chosen in ``sim.world``, for the run with ``seed``.

        One profile for each named world; in ``varied`` each run draws its own.
        """
        if self.world == "varied":
            return self.worlds.varied.draw(seed)
        return getattr(self.worlds, self.world)

    def response_s(self, profile: WorldProfile | None) -> float:
        """The wheels' time constant: the profile's, where it sets one, s."""
        return profile.response_time_s if profile is not None and profile.response_time_s \
            else self.response_time_s
