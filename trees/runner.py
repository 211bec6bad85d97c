"""The tick loop: one tick per frame. It owns the clock and the only way out to the wheels.

Each tick: set ``/clock/now``, perceive, write the Observation and the link state, clear
``/command``, tick the tree, send ``/command`` (or STOP when no behaviour wrote one), and
log one JSON line. An exception in a behaviour sends STOP and ends the run.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from typing import TextIO

import py_trees
from py_trees.common import Access, Status

from behaviours.blackboard import CLOCK, COMMAND, INITIAL, LINK_HEALTHY, OBSERVATION, SENT
from perception.observation import Observation
from transport.codec import STOP, MotionCommand


class MissionError(RuntimeError):
    """A behaviour raised: the robot was stopped; the message names the tick."""


def _culprit(exc: BaseException) -> str:
    """The behaviour whose code raised, from the traceback."""
    name, tb = "the tree", exc.__traceback__
    while tb is not None:
        owner = tb.tb_frame.f_locals.get("self")
        if isinstance(owner, py_trees.behaviour.Behaviour):
            name = owner.name
        tb = tb.tb_next
    return name


class Runner:
    def __init__(self, root: py_trees.behaviour.Behaviour, clock: Callable[[], float],
                 perceive: Callable[[], Observation], send: Callable[[MotionCommand], None],
                 link_healthy: Callable[[], bool], log: TextIO | None = None,
                 tick_times: list[float] | None = None) -> None:
        self.root = root
        self.clock, self.perceive, self.send, self.link_healthy = clock, perceive, send, \
            link_healthy
        self.log = log
        self.tick_times = tick_times
        self.ticks = 0
        self.bb = py_trees.blackboard.Client(name="Runner")
        for key in (CLOCK, OBSERVATION, LINK_HEALTHY, COMMAND, SENT, *INITIAL):
            self.bb.register_key(key=key, access=Access.WRITE)
        for key, value in INITIAL.items():  # a fresh mission, whatever ran before
            self.bb.set(key, value.copy() if isinstance(value, dict | list) else value)

    def running_path(self) -> list[str]:
        """Names from the root down the RUNNING behaviours to the deepest one."""
        node, path = self.root, [self.root.name]
        while True:
            running = [c for c in node.children if c.status == Status.RUNNING]
            if not running:
                return path
            node = running[0]
            path.append(node.name)

    def tick(self) -> Status:
        now = self.clock()
        self.bb.set(CLOCK, now)
        obs = self.perceive()
        self.bb.set(OBSERVATION, obs)
        self.bb.set(LINK_HEALTHY, self.link_healthy())
        self.bb.set(COMMAND, None)
        started = time.perf_counter()
        try:
            # the root's own tick: BehaviourTree.tick would walk every node again for
            # visitors, which this loop does not use
            self.root.tick_once()
        except Exception as exc:
            self.send(STOP)
            raise MissionError(f"tick {self.ticks}: {type(exc).__name__} in "
                               f"{_culprit(exc)}: {exc}; the robot was stopped") from exc
        if self.tick_times is not None:  # measured for benchmarks only
            self.tick_times.append(time.perf_counter() - started)
        cmd = self.bb.get(COMMAND) or STOP
        self.send(cmd)
        self.bb.set(SENT, cmd)
        if self.log is not None:
            self.log.write(json.dumps({
                "tick": self.ticks, "t": round(now, 4), "running": self.running_path(),
                "observation": obs.summary() if obs is not None else None,
                "command": [round(v, 4) for v in cmd.values()]}) + "\n")
        self.ticks += 1
        return self.root.status

    def snapshot(self) -> dict[str, str]:
        """Each behaviour's last status, for ``corral tree --status``."""
        return {node.name: node.status.name for node in self.root.iterate()}
