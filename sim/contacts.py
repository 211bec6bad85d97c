"""The truth of a world's contacts, for the benches: what the robot's learning is held to.

How often a push meeting a ball at a speed takes it in (balls pushed in this world, as a
user would measure a roller: straight on, a few cm off the middle, the push run on as
the robot's is), and the floor's roll time. The simulator's own; the controller never
reads it.
"""

from __future__ import annotations

import numpy as np

from corral.sim.config import SimSettings, WorldProfile
from corral.sim.faults import Faults
from corral.sim.scenario import Scenario, ScenarioBall
from corral.sim.world import World
from corral.transport.codec import MotionCommand

OFF_SIGMA_M = 0.03  # the pushes meet their ball this far off the middle (a normal σ), m


def push_in(sim: SimSettings, profile: WorldProfile | None, speed_mps: float, pushes: int,
            seed: int, run_on_m: float) -> float:
    """The share of ``pushes`` balls taken in, met at ``speed_mps`` over the floor.

    ``profile``: the world's faults (None: the ideal world); each push runs on ``run_on_m``
    past meeting its ball, as the robot's does (``behaviours.track.push_past_m``), its
    command set so the ground speed is ``speed_mps`` at the drawn gain.
    """
    rng = np.random.default_rng([seed, 29])
    start_x, ball_x, dt = 1.0, 1.6, 1.0 / 30
    reach = ball_x - (start_x + sim.body_length_m / 2 - sim.mouth_depth_m)
    taken = 0
    for k in range(pushes):
        y = float(rng.normal(0.0, OFF_SIGMA_M))
        sc = Scenario("intake", 5.0, 3.0, (start_x, 0.0, 0.0), ((0.05, 0.3), (0.05, -0.3)),
                      (ScenarioBall("blue", ball_x, y),), seed)
        faults = None if profile is None else Faults(profile, seed * 1000 + k, (5.0, 3.0),
                                                      sim.wall_height_m)
        gain = faults.gains[0] if faults is not None else 1.0
        command = min(1.0, speed_mps / (sim.forward_full_mps * gain))
        w = World(sc, sim, faults=faults)
        for _ in range(int((reach + run_on_m) / speed_mps / dt) + 10):
            w.step(MotionCommand(forward=command), dt)
        for _ in range(30):
            w.step(MotionCommand(), dt)
        taken += w.balls[0].state == "carried"
    return taken / pushes


def roll_time_s(profile: WorldProfile | None) -> float:
    """The world's floor: a rolling ball's speed falls by e in this long, s."""
    return (profile.roll_time_s if profile is not None else 0.0) or World.ROLL_TIME_S
