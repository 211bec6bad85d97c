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


def sim_arena(settings: Settings, balls: tuple[tuple[str, float, float], ...],
              start: tuple[float, float, float] = (0.45, 0.0, 0.0), roll: float = 0.0,
              roll_time_s: float = 0.0) -> World:
    """The ideal robot in an arena with these balls (colour, world x, y): the simulator's
    own contacts push them (a brushed ball rolling on at ``roll`` times the push, on a floor
    of ``roll_time_s``, 0: the simulator's own) and its mouth takes them in."""
    from corral.sim.scenario import ScenarioBall
    arena = Scenario("balls", 5.0, 3.0, start, ((0.05, 0.3), (0.05, -0.3)),
                     tuple(ScenarioBall(c, x, y) for c, x, y in balls), 0)
    sim = settings.sim
    faults = None
    if roll > 0 or roll_time_s > 0:
        faults = Faults(dataclasses.replace(sim.worlds.ideal, roll=roll, roll_time_s=roll_time_s),
                        0, (5.0, 3.0), sim.wall_height_m)
    return World(arena, sim, faults=faults)


def seen(world: World, now: float, frame: int, near_m: float = 0.5, far_m: float = 4.0,
         half_fov_deg: float = 34.0):
    """What a plain camera on the world's robot sees now: its balls on the floor in view and
    the basket's green balls, robot frame, exactly (the test's camera: the model
    perception's geometry, no noise)."""
    import math

    from corral.perception.geometry import Pose2
    from corral.perception.observation import Observation
    from tests.behaviour_harness import balls as make
    pose = Pose2(*world.pose)
    view: dict[str, list[tuple[float, float]]] = {"blue": [], "red": [], "green": []}
    places = [(b.color, b.x, b.y) for b in world.balls if b.state == "floor"]
    greens = [("green", x, y) for x, y in world.scenario.green]
    for colour, x, y in [*places, *greens]:
        rel = pose.relative((x, y))
        if near_m <= rel[0] <= far_m and \
                abs(math.atan2(rel[1], rel[0])) <= math.radians(half_fov_deg):
            view[colour].append(rel)
    return Observation(now, make(view["blue"]), make(view["red"]), make(view["green"]),
                       frame=frame)
