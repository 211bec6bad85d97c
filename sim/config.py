"""Settings of the embedded world (config key ``sim``)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal


@dataclass(frozen=True)
class SimSettings:
    """The simulated robot, arena and sensors.

    Full-scale speeds are what a command of 1.0 gives. They default to 0.5 m/s and 90 °/s:
    the 2019 behaviours commanded 30-60 % of full scale, which puts the simulated robot at
    the 0.2-0.3 m/s and 30-50 °/s that let the best 2019 teams finish in 30-34 s.
    """

    perception: Literal["render", "model"]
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
