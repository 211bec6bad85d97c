"""``corral replay``'s work: the mission tree ticked again on a run's logged inputs.

run.mcap's ``/tick`` holds, each tick, everything the tree read (trees.logs.ticklog); its
``/run`` holds the settings the run had (both read by trees.logs.reader). Ticking a fresh
tree on those inputs, with those settings, gives every command again to the bit, on a
simulated run or a real one: a regression check. With other settings, the first tick whose
command differs is the answer to "what would this change have done there", with what each
node did on both sides.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from typing import Any

import py_trees

from corral.perception.observation import Observation
from corral.transport.codec import MotionCommand
from corral.trees.logs.reader import RunData
from corral.trees.logs.ticklog import command_json, observation_from_json
from corral.trees.mission import command_filters, create_mission_tree
from corral.trees.runner import Runner
from corral.trees.settings import Settings


@dataclass
class Divergence:
    """The first tick whose command differs, with what each side's nodes did there."""

    tick: int
    t: float
    logged: list[float]
    replayed: list[float]
    logged_running: list[str]
    replayed_running: list[str]
    logged_transitions: list[list[str]]
    replayed_transitions: list[list[str]]
    unlike: list[tuple[str, str, str]]  # (path, logged status, replayed status) where they differ

    def text(self) -> str:
        """The report, a few lines."""
        def moves(rows: list[list[str]]) -> str:
            return "\n".join(f"      {p}: {a} -> {b}" for p, a, b in rows) or "      (none)"
        return (f"first difference at tick {self.tick} (t = {self.t:.3f} s):\n"
                f"  logged   command {_cmd(self.logged)}\n"
                f"  replayed command {_cmd(self.replayed)}\n"
                f"  logged   running {' > '.join(self.logged_running)}\n"
                f"  replayed running {' > '.join(self.replayed_running)}\n"
                f"  logged   status changes:\n{moves(self.logged_transitions)}\n"
                f"  replayed status changes:\n{moves(self.replayed_transitions)}\n"
                f"  nodes whose status differs (logged -> replayed):\n"
                f"{moves([list(u) for u in self.unlike])}")


def _cmd(values: list[float]) -> str:
    names = ("forward", "left", "turn", "roller", "lift")
    return " ".join(f"{n}={v:+.4f}" for n, v in zip(names, values, strict=True))


@dataclass
class ReplayResult:
    """What a replay gave: ticks replayed, how many commands were the same, the first not."""

    ticks: int
    same: int
    first: Divergence | None
    runner: Runner
    stopped_at: float | None  # the clock of the last tick replayed


class _Inputs:
    """The runner's clock, perceive and link, from the logged records one tick at a time."""

    def __init__(self) -> None:
        self.record: dict[str, Any] = {}
        self.obs: Observation | None = None

    def clock(self) -> float:
        return float(self.record["clock"])

    def perceive(self) -> Observation | None:
        if self.record["fresh"]:  # a new frame: a new object, as the tree first got it
            self.obs = observation_from_json(self.record["observation"])
        return self.obs

    def link(self) -> bool:
        return bool(self.record["link"])


def replay(data: RunData, settings: Settings, at: float | None = None,
           until: float | None = None) -> ReplayResult:
    """Ticks a fresh mission tree on ``data``'s inputs until the end, ``until`` or ``at``.

    ``at`` stops at the first tick at or after it (to show the tree there); commands are
    compared with the logged ones tick by tick.
    """
    inputs, sent = _Inputs(), list[MotionCommand]()
    runner = Runner(create_mission_tree(settings), clock=inputs.clock,
                    perceive=inputs.perceive, send=sent.append, link_healthy=inputs.link,
                    filters=command_filters(settings), records=True)
    same, first, last = 0, None, None
    logged = {path: "INVALID" for path in runner.paths}  # each node's status in the log
    for record in data.ticks:
        if until is not None and record["clock"] > until + 1e-9:
            break
        inputs.record = record
        runner.tick()
        last = float(record["clock"])
        logged.update({path: to for path, _, to in record["transitions"]})
        replayed = command_json(sent[-1])
        if replayed == record["command"]:
            same += 1
        elif first is None:
            rec: dict[str, Any] = runner.record
            first = Divergence(int(record["tick"]), last, record["command"], replayed,
                               record["running"], list(rec["running"]),
                               record["transitions"], list(rec["transitions"]),
                               [(p, logged.get(p, "?"), n.status.name) for p, n in
                                zip(runner.paths, runner.nodes, strict=True)
                                if logged.get(p) != n.status.name])
        if at is not None and last >= at - 1e-9:
            break
    return ReplayResult(runner.ticks, same, first, runner, last)


def tree_at(result: ReplayResult) -> str:
    """The tree as it stood at the last tick replayed, with its statuses and the blackboard."""
    out = io.StringIO()
    out.write(f"t = {result.stopped_at:.3f} s (tick {result.ticks - 1})\n")
    out.write(py_trees.display.unicode_tree(result.runner.root, show_status=True) + "\n")
    out.write(py_trees.display.unicode_blackboard() + "\n")
    return out.getvalue()


