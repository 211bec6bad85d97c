"""The simulator's own drive as a test's truth: its latency, dead band, gains and response.

A test of how the controller copes with slow, late or weak wheels drives this, configured
apart from the controller's own calibration, so the controller's model (``Odometry``) is
checked against the world, never against itself.
"""

from __future__ import annotations

import dataclasses

from corral.sim.faults import Faults
from corral.sim.scenario import Scenario
from corral.sim.world import World
from corral.trees.settings import Settings


def sim_wheels(settings: Settings, *, response_s: float, latency_s: float = 0.0,
               dead_band: float = 0.0, gains: tuple[float, float, float] = (1.0, 1.0, 1.0),
               start: tuple[float, float, float] = (0.45, 0.0, 0.0)) -> World:
    """An empty arena whose robot has exactly this drive (no slip, no drift, no camera)."""
    sim = dataclasses.replace(settings.sim, response_time_s=response_s)
    profile = dataclasses.replace(sim.worlds.ideal, latency_max_s=latency_s, dead_band=dead_band,
                                  response_time_s=response_s, gain_forward=gains[0],
                                  gain_lateral=gains[1], gain_turn=gains[2])
    faults = Faults(profile, 0, (5.0, 3.0), sim.wall_height_m)
    faults.latency_s = latency_s  # exactly, not drawn from [0, latency_s]
    arena = Scenario("wheels", 5.0, 3.0, start, ((0.05, 0.3), (0.05, -0.3)), (), 0)
    return World(arena, sim, faults=None if faults.ideal else faults)
