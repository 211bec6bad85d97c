"""A run's log read back: run.mcap's ``/run`` and ``/tick`` records, checked.

``corral replay`` and ``corral fit-world`` read logs only through here, so a file that is
not a corral run log (another schema, truncated, not MCAP) is the same one line for both.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from corral.trees.logs.ticklog import RUN_SCHEMA, TICK_SCHEMA
from corral.trees.settings import Settings, SettingsError, build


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
