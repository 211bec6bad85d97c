"""The one seam behaviour tests isolate: a blackboard the test writes, and a clock it moves.

Follows py_trees' own test idiom: build the behaviour, tick it with ``tick_once``, and
assert its status and what it wrote.
"""

from __future__ import annotations

import math

import py_trees
from py_trees.common import Access

from corral.behaviours import blackboard as K
from corral.behaviours.algorithms.order import Plan
from corral.perception.geometry import Pose2
from corral.perception.observation import Ball, Observation
from corral.transport.codec import STOP, MotionCommand


def balls(points) -> tuple[Ball, ...]:
    return tuple(Ball(x, y, math.hypot(x, y), 10.0) for x, y in points)


class Board:
    """Writes every contract key, like the runner does. ``/mission/pose`` follows what the
    behaviour commands, as Localise's would on a drive whose true gains are ``gains``
    against ``drive`` (when given): a stand-in for the world and a perfect localiser."""

    def __init__(self, dt: float = 1 / 30, drive=None,
                 gains: tuple[float, float, float] = (1.0, 1.0, 1.0), wheels=None) -> None:
        """``wheels``: the simulator's own robot (a sim World, ``tests/sim_wheels.py``) whose
        latency, dead band, gains and response the body follows; without, the body moves at
        once as ``drive`` says, at ``gains``."""
        py_trees.blackboard.Blackboard.clear()
        self.client = py_trees.blackboard.Client(name="test")
        for key in (k.name for k in K.KEYS):
            self.client.register_key(key=key, access=Access.WRITE)
        for key, value in K.INITIAL.items():
            self.client.set(key, value.copy() if isinstance(value, dict | list) else value)
        self.dt = dt
        self.now = 0.0
        self.set(K.CLOCK, 0.0)
        self.see()
        self.set(K.LINK_HEALTHY, True)
        self.set(K.POSE, (0.45, 0.0, 0.0))
        self.drive, self.gains = drive, gains
        self.wheels = wheels
        if wheels is not None:
            self.set(K.POSE, tuple(wheels.pose))

    def set(self, key: str, value: object) -> None:
        if key == K.POSE and value is not None:
            value = Pose2(*value)  # as Localise writes it
        self.client.set(key, value)

    def get(self, key: str) -> object:
        return self.client.get(key)

    def remember_red(self, red, driving: bool = True) -> None:
        """Red balls in the memory (robot frame), while driving ahead (or standing still)."""
        self.set(K.RED_MEMORY, tuple(red))
        self.set(K.SENT, MotionCommand(forward=0.35 if driving else 0.0))  # what it drives now

    def see(self, blue=(), red=(), green=(), hidden=None, stamp=None, frame=-1) -> None:
        self.set(K.OBSERVATION, Observation(self.now if stamp is None else stamp, balls(blue),
                                            balls(red), balls(green), hidden, frame=frame))

    def plan(self, **fields) -> Plan:
        base = dict(mode="optimal", order=(0, 1, 2), targets=((2, 0), (3, 1), (3, -1)),
                    angles=(0.0, 0.5, -0.5, 1.0), cost_s=10.0, dodges=0, unseen=0,
                    collected_by=(1, 2, 3))
        base.update(fields)
        plan = Plan(**base)
        self.set(K.PLAN, plan)
        return plan

    def tick(self, behaviour: py_trees.behaviour.Behaviour) -> tuple[py_trees.common.Status,
                                                                      MotionCommand]:
        """One tick at the current time, then the clock moves on; returns what it commanded
        (STOP when it wrote nothing, as the runner would send)."""
        self.set(K.CLOCK, self.now)
        self.set(K.COMMAND, None)
        behaviour.tick_once()
        cmd = self.get(K.COMMAND) or STOP
        self.set(K.SENT, cmd)
        self.move(cmd)
        self.now += self.dt
        return behaviour.status, cmd

    def move(self, cmd: MotionCommand) -> None:
        """The body moves one tick under ``cmd`` (in the simulator's world, when given)."""
        if self.wheels is not None:
            self.wheels.step(cmd, self.dt)
            self.set(K.POSE, tuple(self.wheels.pose))
        elif self.drive is not None:
            dx, dy, dyaw = self.drive.motion(cmd.forward, cmd.left, cmd.turn, self.dt,
                                             self.gains)
            x, y, yaw = self.get(K.POSE)
            c, s = math.cos(yaw), math.sin(yaw)
            self.set(K.POSE, (x + c * dx - s * dy, y + s * dx + c * dy, yaw + dyaw))


def model_balls(settings, balls=None):
    """The mission's ball model (ModelBalls) as trees/mission.py builds it from ``settings``
    (``balls``: other ball-model settings)."""
    from corral.behaviours.balls import ModelBalls
    b = settings.behaviours
    return ModelBalls(b.balls if balls is None else balls, b.memory, b.localise, b.arena,
                      b.intake, b.drive,
                      match_m=b.fetch.match_m, ball_radius_m=settings.detector.ball_diameter_m / 2,
                      expected=settings.planner.expected_blue)


def look_until_done(board: Board, behaviour: py_trees.behaviour.Behaviour, seconds: float
                    ) -> tuple[py_trees.common.Status, bool]:
    """Ticks ``behaviour`` with a new (empty) frame each tick until it ends or ``seconds``
    pass: its last status, and whether it ever backed off."""
    backed, status = False, py_trees.common.Status.RUNNING
    for frame in range(int(seconds / board.dt)):
        board.see(frame=frame)
        status, cmd = board.tick(behaviour)
        backed |= cmd.forward < 0
        if status != py_trees.common.Status.RUNNING:
            break
    return status, backed
