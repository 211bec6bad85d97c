"""One tick of the mission. The runner owns the clock and the only way out to the wheels.

Each tick: set ``/clock/now``, perceive, write the Observation and the link state, clear
``/command``, tick the tree, pass ``/command`` through the command filters in their order
(never STOP: a STOP reaches the wheels unchanged), send it (or STOP when no behaviour wrote
one), and make the tick's record (trees.logs.ticklog: everything the tree read, and what it did),
written as one JSON line. An exception in a behaviour sends STOP and ends the run.
How often ticks come is the caller's: lock-step with the simulated world, or at a fixed
rate on the robot (``trees.run.robot``).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Iterable, Sequence
from typing import Any, Protocol, TextIO

import py_trees
from py_trees.common import Access, Status

from corral.behaviours.algorithms.limits import Limit
from corral.behaviours.blackboard import (
    BALLS,
    CLOCK,
    COMMAND,
    CONTACTS,
    DRIVE_GAINS,
    GAINS_SIGMA,
    HELD,
    INITIAL,
    KEYS,
    LINK_HEALTHY,
    MISSING,
    OBSERVATION,
    POSE,
    POSE_COV,
    RAW_OBSERVATION,
    RESPONSE_ERROR,
    ROUTE,
    SENT,
    WANTED,
    YAW_DRIFT,
    BlackboardValues,
    Client,
)
from corral.behaviours.filters import within
from corral.perception.geometry import Point
from corral.perception.observation import Observation
from corral.transport.codec import STOP, MotionCommand
from corral.trees.logs.ticklog import TICK_SCHEMA, command_json, confirmed_json, observation_json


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


class CommandFilter(Protocol):
    """Adjusts what the tree commanded (wall keep-out, speed limits), after the tree.

    It says so as limits on the command (behaviours/filters.py); the runner solves every
    filter's limits together.
    """

    name: str

    @property
    def reads(self) -> tuple[str, ...]:
        """The blackboard keys it needs (read-only, so a filter may name any number)."""
        ...

    def limits(self, cmd: MotionCommand, values: BlackboardValues) -> list[Limit]:
        """The limits on ``cmd``; ``values`` holds the keys named in ``reads``."""
        ...


def apply_filters(filters: Sequence[CommandFilter], cmd: MotionCommand,
                  value: Callable[[str], object]) -> tuple[MotionCommand, list[str]]:
    """``cmd`` kept within every filter's limits at once, and the names of those it broke.

    ``value`` gives a blackboard key's value. STOP passes through untouched.
    """
    if cmd == STOP:
        return cmd, []
    limits = [lim for f in filters for lim in f.limits(cmd, {key: value(key) for key in f.reads})]
    return within(cmd, limits)


def node_paths(root: py_trees.behaviour.Behaviour) -> list[str]:
    """Each node's path from the root ("Mission/Safely/Run/..."), in ``root.iterate()`` order."""
    paths: dict[int, str] = {}

    def walk(node: py_trees.behaviour.Behaviour, path: str) -> None:
        paths[id(node)] = path
        for child in node.children:
            walk(child, f"{path}/{child.name}")
    walk(root, root.name)
    return [paths[id(node)] for node in root.iterate()]


def stage_of(node: py_trees.behaviour.Behaviour) -> str:
    """The mission stage (behaviours.base.STAGES) a running ``node`` counts to; "other"."""
    return str(getattr(node, "stage", "other"))


class Runner:
    """Ticks the tree, filters its command and sends it; owns the clock."""
    def __init__(self, root: py_trees.behaviour.Behaviour, clock: Callable[[], float],
                 perceive: Callable[[], Observation | None],
                 send: Callable[[MotionCommand], None],
                 link_healthy: Callable[[], bool], log: TextIO | None = None,
                 tick_times: list[float] | None = None,
                 filters: Sequence[CommandFilter] = (), records: bool | None = None) -> None:
        """``records``: make each tick's record (default: when there is a ``log``)."""
        self.root = root
        self.records = log is not None if records is None else records
        self.filters = tuple(filters)
        self.clock, self.perceive, self.send, self.link_healthy = clock, perceive, send, \
            link_healthy
        self.log = log
        self.tick_times = tick_times
        self.ticks = 0
        self.nodes = list(root.iterate())  # the tree's shape never changes during a run
        self.paths = node_paths(root)
        self.statuses = [node.status for node in self.nodes]
        self.record: dict[str, Any] = {}  # the last tick's, as logged (JSON)
        self.last_obs: Observation | None = None
        self.last_filtered: tuple[str, ...] = ()  # the filters that changed the last command
        self.bb = Client(name="Runner")
        for key in (CLOCK, RAW_OBSERVATION, LINK_HEALTHY, COMMAND, SENT, WANTED):
            self.bb.register_key(key=key, access=Access.WRITE)
        self.watch = Client(name="Logs")  # what the logs show; reads only
        for key in (k.name for k in KEYS):
            self.watch.register_key(key=key, access=Access.READ)
        fresh = py_trees.blackboard.Client(name="Fresh mission")
        for key, value in INITIAL.items():  # a fresh mission, whatever ran before
            fresh.register_key(key=key, access=Access.WRITE)
            fresh.set(key, value.copy() if isinstance(value, dict | list) else value)
        self.reader = Client(name="Command filters")
        for key in {k for f in self.filters for k in f.reads}:
            self.reader.register_key(key=key, access=Access.READ)

    def running_nodes(self) -> list[py_trees.behaviour.Behaviour]:
        """From the root down the RUNNING behaviours to the deepest one."""
        node, path = self.root, [self.root]
        while True:
            running = [c for c in node.children if c.status == Status.RUNNING]
            if not running:
                return path
            node = running[0]
            path.append(node)

    def stage(self) -> str:
        """The mission stage (behaviours.base.STAGES) of the deepest RUNNING behaviour.

        "other" when that is no stage's (nothing running, a composite).
        """
        return stage_of(self.running_nodes()[-1])

    def mission_state(self) -> dict[str, Any]:
        """What the mission holds and drives, as the logs show it (world frame, m)."""
        def places(points: Iterable[Point]) -> list[list[float]]:
            return [[round(x, 3), round(y, 3)] for x, y in points]
        route = self.watch.get(ROUTE)
        held = [{"at": round(h.at, 3), "place": places([h.place])[0], "sure": h.sure,
                 "ball": h.ball, "looked": h.looked}
                for h in self.watch.get(HELD)]
        balls = [{"id": b.id, "colour": b.colour, "place": places([b.xy])[0],
                  "velocity": [round(b.vx, 3), round(b.vy, 3)], "state": b.state,
                  "cov": [[round(v, 6) for v in row] for row in b.cov],
                  "moved": b.moved_at is not None, "target": b.target}
                 for b in self.watch.get(BALLS)]
        return {"held": held, "missing": places(self.watch.get(MISSING)), "balls": balls,
                "route": {"leg": route.leg, "points": places(route.points),
                          "replans": route.replans, "forced": route.forced,
                          "stalls": route.stalls, "handed": route.handed}}

    def running_path(self) -> list[str]:
        """Names from the root down the RUNNING behaviours to the deepest one."""
        return [node.name for node in self.running_nodes()]

    def tick(self) -> Status:
        """One tick: clock, observation, tree, filters, send, log."""
        now = self.clock()
        self.bb.set(CLOCK, now)
        obs = self.perceive()
        self.bb.set(RAW_OBSERVATION, obs)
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
        wanted = self.bb.get(COMMAND) or STOP
        cmd, changed_by = self.filtered(wanted)
        self.last_filtered = tuple(changed_by)
        self.send(cmd)
        self.bb.set(SENT, cmd)
        self.bb.set(WANTED, wanted)
        if self.records:  # a bench's thousands of missions need none
            self.record = self.make_record(now, obs, wanted, cmd)
        if self.log is not None:
            self.log.write(json.dumps(self.record) + "\n")
        self.ticks += 1
        return self.root.status

    def transitions(self) -> list[list[str]]:
        """Each node whose status this tick changed: [its path, from, to]."""
        out = []
        for i, node in enumerate(self.nodes):
            if node.status != self.statuses[i]:
                out.append([self.paths[i], self.statuses[i].name, node.status.name])
                self.statuses[i] = node.status
        return out

    def make_record(self, now: float, obs: Observation | None, wanted: MotionCommand,
                    cmd: MotionCommand) -> dict[str, Any]:
        """The tick as the logs carry it (schema corral.tick/1, docs/contracts.md)."""
        nodes = self.running_nodes()
        fresh, self.last_obs = obs is not self.last_obs, obs
        pose, cov = self.watch.get(POSE), self.watch.get(POSE_COV)
        return {
            "schema": TICK_SCHEMA, "tick": self.ticks, "t": round(now, 4), "clock": now,
            "link": bool(self.watch.get(LINK_HEALTHY)), "observation": observation_json(obs),
            "fresh": fresh, "wanted": command_json(wanted), "command": command_json(cmd),
            "filtered": self.last_filtered, "running": [n.name for n in nodes],
            "doing": nodes[-1].feedback_message, "transitions": self.transitions(),
            "confirmed": confirmed_json(self.watch.get(OBSERVATION)),
            "pose": None if pose is None else [float(v) for v in pose],
            "pose_cov": None if cov is None else [[float(v) for v in row] for row in cov],
            "gains": list(self.watch.get(DRIVE_GAINS)), "drift": self.watch.get(YAW_DRIFT),
            "gains_sigma": None if (sigma := self.watch.get(GAINS_SIGMA)) is None
            else [float(v) for v in sigma],
            "response_error": self.watch.get(RESPONSE_ERROR),
            "contacts": None if (learned := self.watch.get(CONTACTS)) is None
            else learned.as_json(),
            "mission": self.mission_state()}

    def filtered(self, cmd: MotionCommand) -> tuple[MotionCommand, list[str]]:
        """``cmd`` through every filter in order, and the names of those that changed it.

        STOP passes through untouched.
        """
        return apply_filters(self.filters, cmd, self.reader.get)

    def stop(self) -> None:
        """Send STOP now, outside a tick (a camera or link problem, the end of a run)."""
        self.send(STOP)
        self.bb.set(SENT, STOP)

    def snapshot(self) -> dict[str, str]:
        """Each behaviour's last status, for ``corral tree --status``."""
        return {node.name: node.status.name for node in self.nodes}
