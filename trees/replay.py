"""``corral replay``: the mission tree ticked again on a run's logged inputs and clock.

run.mcap's ``/tick`` holds, each tick, everything the tree read (trees.ticklog); its
``/run`` holds the settings the run had. Ticking a fresh tree on those inputs, with those
settings, gives every command again to the bit, on a simulated run or a real one: a
regression check. With other settings, the first tick whose command differs is the answer
to "what would this change have done there", with what each node did on both sides.
"""

from __future__ import annotations

import io
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import py_trees

from corral.perception.observation import Observation
from corral.transport.codec import MotionCommand
from corral.trees.mission import command_filters, create_mission_tree
from corral.trees.runner import Runner
from corral.trees.settings import Settings, SettingsError, build
from corral.trees.ticklog import RUN_SCHEMA, TICK_SCHEMA, command_json, observation_from_json


class LogError(SettingsError):
    """A log that cannot be read as a corral run; the message is one line naming it."""


@dataclass
class RunData:
    """One run's log: its ``/run`` record and its ticks, in order."""

    path: Path
    run: dict[str, Any]
    ticks: list[dict[str, Any]]
    topics: set[str] = field(default_factory=set)  # every channel the file holds

    def settings(self) -> Settings:
        """The settings the run had, as its ``/run`` record carries them."""
        return build(Settings, self.run["settings"], self.path)


MCAP_MAGIC = b"\x89MCAP0\r\n"


def _messages(path: Path, topics: tuple[str, ...]) -> Iterator[tuple[str, bytes]]:
    """(topic, data) of ``topics`` in log-time order, or LogError for a file that is no MCAP."""
    from mcap.reader import make_reader

    with path.open("rb") as f:
        if f.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
            raise LogError(f"{path}: not an MCAP file (expected a run.mcap from corral sim "
                           "or corral run)")
        f.seek(0)
        reader = make_reader(f)
        try:
            for _, channel, message in reader.iter_messages(topics=list(topics)):
                yield channel.topic, message.data
        except Exception as exc:  # the mcap library's errors have no common base
            raise LogError(f"{path}: truncated or damaged MCAP file ({type(exc).__name__}: "
                           f"{exc}); was the run stopped before it closed its log?") from None


def _topics(path: Path) -> set[str]:
    """Every channel in the file."""
    from mcap.reader import make_reader

    with path.open("rb") as f:
        try:
            summary = make_reader(f).get_summary()
        except Exception:  # a file without its summary: the message pass reports it
            return set()
    return set() if summary is None else {c.topic for c in summary.channels.values()}


def read_run(path: str | Path, topics: tuple[str, ...] = ("/run", "/tick")) -> RunData:
    """A run's log (run.mcap, or the folder holding it), checked; LogError names what is wrong.

    Only ``topics`` are read: ``corral fit-world`` never reads a channel that only the
    simulator writes.
    """
    import json

    path = Path(path)
    if path.is_dir():
        path = path / "run.mcap"
    if not path.is_file():
        raise LogError(f"{path}: no such file")
    run: dict[str, Any] | None = None
    ticks: list[dict[str, Any]] = []
    for topic, data in _messages(path, topics):
        record = json.loads(data)
        if topic == "/run":
            run = record
        else:
            ticks.append(record)
    if run is None:
        raise LogError(f"{path}: no /run channel: not a corral run log of schema {RUN_SCHEMA} "
                       "(written by a corral before replay, or not by corral)")
    if run.get("schema") != RUN_SCHEMA or run.get("tick_schema") != TICK_SCHEMA:
        raise LogError(f"{path}: schema {run.get('schema')} with ticks {run.get('tick_schema')}; "
                       f"this corral reads {RUN_SCHEMA} with ticks {TICK_SCHEMA}")
    if not ticks:
        raise LogError(f"{path}: no /tick records: the run logged no tick")
    return RunData(path, run, ticks, _topics(path))


def without_sim_only(src: Path, dst: Path) -> None:
    """A copy of the log ``src`` without the channels only the simulator writes.

    What a real robot's log of the same run would hold: ``/run`` names them.
    """
    import json

    from mcap.reader import make_reader
    from mcap.writer import Writer

    sim_only = set(read_run(src).run.get("sim_only", ()))
    with src.open("rb") as f, dst.open("wb") as g:
        reader, writer = make_reader(f), Writer(g)
        writer.start()
        schemas: dict[int, int] = {}
        channels: dict[int, int] = {}
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            if channel.topic in sim_only:
                continue
            if schema is not None and schema.id not in schemas:
                schemas[schema.id] = writer.register_schema(schema.name, schema.encoding,
                                                            schema.data)
            if channel.id not in channels:
                channels[channel.id] = writer.register_channel(
                    channel.topic, channel.message_encoding,
                    schemas.get(channel.schema_id, 0), channel.metadata)
            data = message.data
            if channel.topic == "/run":  # nor the simulator's own settings
                run = json.loads(data)
                run["settings"].pop("sim", None)
                run["sim_only"] = []
                data = json.dumps(run).encode()
            writer.add_message(channels[channel.id], message.log_time, data,
                               message.publish_time)
        writer.finish()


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


