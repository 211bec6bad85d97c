"""The embedded world as the controller meets it: a camera and a myRIO on loopback.

The embedded world as the controller meets it: a camera that gives Frames (or, in model
mode, Observations) and a simulated myRIO on a loopback TCP port. Nothing else connects the
two sides.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

from corral.perception.frame import CameraSettings, Frame
from corral.perception.observation import Observation
from corral.sim.camera import Gates, SimCamera
from corral.sim.config import SimSettings
from corral.sim.endpoint import MyRioEndpoint
from corral.sim.faults import Faults
from corral.sim.scenario import Scenario
from corral.sim.world import World
from corral.transport.codec import FrameMap


def miswired(fmap: FrameMap, mistake: str) -> FrameMap:
    """How the simulated robot is really wired, given the controller's ``fmap``.

    ``mistake`` (``sim.miswiring``) is ``none``, a reversed sign (``turn_sign``), or two
    swapped indices (``forward_left``): the bring-up mistakes calibrate-drive must catch.
    """
    if mistake == "none":
        return fmap
    if mistake.endswith("_sign"):
        return dataclasses.replace(fmap, **{mistake: -getattr(fmap, mistake)})
    a, b = mistake.split("_")
    return dataclasses.replace(fmap, **{f"{a}_index": getattr(fmap, f"{b}_index"),
                                        f"{b}_index": getattr(fmap, f"{a}_index")})


class SimulatedRobot:
    """The world, its camera and its myRIO endpoint, stepped in lock-step with the ticks."""
    def __init__(self, scenario: Scenario, sim: SimSettings, camera: CameraSettings,
                 fmap: FrameMap, gates: Gates,
                 frames: Callable[[], bytes | None] | None = None) -> None:
        """``frames``: the myRIO frames from an in-process mailbox instead of a loopback port."""
        self.scenario, self.sim = scenario, sim
        faults = None if sim.world == "ideal" else Faults(
            sim.profile_for(scenario.seed), scenario.seed, (scenario.length, scenario.width),
            sim.wall_height_m)
        self.faults = faults
        self.world = World(scenario, sim, faults=faults)
        self.camera = SimCamera(self.world, camera, sim, gates, seed=scenario.seed,
                                faults=faults)
        self.endpoint = MyRioEndpoint(miswired(fmap, sim.miswiring), sim.command_timeout_s,
                                      sim.myrio_watchdog_s, frames=frames)
        self.dt = 1.0 / camera.fps
        self.steps = 0

    @property
    def port(self) -> int:
        """The simulated myRIO's loopback port."""
        return self.endpoint.port

    def connected(self) -> None:
        """Takes the controller's connection once its client has connected.

        The controller's client has connected: take its connection (see
        :meth:`MyRioEndpoint.accept`).
        """
        self.endpoint.accept()

    def advance(self) -> None:
        """Wait for the controller's next myRIO frame, then step the world by one frame time."""
        self.world.step(self.endpoint.next_command(self.world.time), self.dt)
        self.steps += 1

    def frame(self) -> Frame | None:
        """This tick's rendered frame, or None when it does not come (a drop or a stall)."""
        return self.camera.frame()

    def observation(self) -> Observation | None:
        """This tick's modelled Observation, or None when its frame does not come."""
        return self.camera.observe()

    def finished(self) -> str | None:
        """Why the world itself ends the run now, or None."""
        w = self.world
        if w.count("red", "carried") or w.count("red", "delivered"):
            return "collected a red ball"
        if w.count("blue", "delivered") == w.blue_total:
            return f"released {w.blue_total} blue balls into the basket"
        if w.time >= self.sim.time_limit_s - 1e-9:
            return f"time limit of {self.sim.time_limit_s:g} s reached"
        return None

    def summary(self, planner: str, ticks: int, reason: str) -> dict[str, Any]:
        """The fixed summary object (docs/contracts.md).

        With ``profile``: the faults this run's robot and camera were drawn with (in
        ``varied``, this seed's own), so the run can be made again from its summary.
        """
        w = self.world
        delivered = w.count("blue", "delivered")
        red_collected = w.count("red", "carried") + w.count("red", "delivered")
        success = (delivered == w.blue_total and red_collected == 0 and w.red_touched == 0
                   and w.wall_hits == 0 and w.time <= self.sim.time_limit_s + 1e-9)
        return {"scenario": self.scenario.name, "success": success,
                "time_s": round(w.time, 3),
                "blue_collected": delivered + w.count("blue", "carried"),
                "blue_delivered": delivered, "red_collected": red_collected,
                "red_touched": w.red_touched, "wall_hits": w.wall_hits, "ticks": ticks,
                "planner": planner, "world": self.sim.world, "reason": reason,
                "profile": None if self.faults is None else dataclasses.asdict(self.faults.p)}

    def close(self) -> None:
        """Closes the simulated myRIO."""
        self.endpoint.close()
