"""The seams mission tests isolate: a runner fed by the test (the whole mission tree on
scripted Observations, a test clock and a recording link), and the simulated robot alone."""

from __future__ import annotations

import dataclasses
import io

from py_trees.common import Status

from corral.perception.observation import Observation
from corral.sim.camera import Gates
from corral.sim.robot import SimulatedRobot
from corral.sim.scenario import Scenario, ScenarioBall
from corral.trees.mission import command_filters, create_mission_tree
from corral.trees.runner import Runner
from tests.behaviour_harness import balls

SURVEY_VIEW = dict(blue=[(2.6, 0.2), (3.1, -0.6), (3.6, 0.8)], red=[(3.0, 0.1)],
                   green=[])


class Script:
    """A runner fed by the test: a clock, scripted Observations and a recording link."""

    def __init__(self, settings, **view) -> None:
        self.now, self.sent, self.healthy = 0.0, [], True
        self.view, self.stale = dict(view or SURVEY_VIEW), False
        self.frame = 0
        self.log = io.StringIO()
        self.runner = Runner(create_mission_tree(settings), clock=lambda: self.now,
                             perceive=self.perceive, send=self.sent.append,
                             link_healthy=lambda: self.healthy, log=self.log,
                             filters=command_filters(settings))

    def perceive(self) -> Observation:
        stamp = self.now - 1.0 if self.stale else self.now
        v = self.view
        self.frame += 1  # a new frame every tick
        return Observation(stamp, balls(v["blue"]), balls(v["red"]), balls(v["green"]),
                           frame=self.frame)

    def tick(self, n: int = 1) -> Status:
        for _ in range(n):
            status = self.runner.tick()
            self.now += 1 / 30
        return status

    def bb(self, key: str) -> object:
        return self.runner.watch.get(key)


def model_settings(settings):
    """``settings`` with the fast geometric perception."""
    return dataclasses.replace(settings, sim=dataclasses.replace(settings.sim,
                                                                 perception="model"))


def simulated_robot(settings, scenario=None, world="ideal"):
    """The simulated robot; the ideal one unless the test is about how a robot errs."""
    sc = scenario or Scenario("t", 5.0, 3.0, (1.0, 0.0, 0.0), ((0.05, 0.3), (0.05, -0.3)),
                              (ScenarioBall("blue", 3.0, 1.0),), 3)
    sim = dataclasses.replace(settings.sim, world=world)
    return SimulatedRobot(sc, sim, settings.camera, settings.myrio.frame,
                          Gates.of(settings.detector))
