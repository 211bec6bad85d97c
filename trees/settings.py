"""Settings loading: ``config/default.yaml`` overlaid with a user file, into frozen dataclasses.

Each settings type lives with the part that uses it; this module only assembles them and
checks every value against the field's type and its ``range``/``choices`` metadata, so a
bad file stops start-up with one line naming the file, the key path and what was expected.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import sys
import types
import typing
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Literal

from corral.behaviours.algorithms.order import PlannerSettings
from corral.behaviours.settings import (
    BehaviourSettings,
    CalibrateDriveSettings,
    CalibrateIntakeSettings,
)
from corral.config import key_name, read_yaml
from corral.perception.confirm import ConfirmSettings
from corral.perception.detector import DetectorSettings
from corral.perception.frame import CameraSettings
from corral.perception.survey import SurveySettings
from corral.sim.config import SimSettings
from corral.transport.client import LinkSettings
from corral.trees.logs.runlog import LogSettings
from corral.trees.run.teleop import TeleopSettings


class SettingsError(ValueError):
    """A user's configuration mistake; its message is the one line the CLI prints."""


@dataclass(frozen=True)
class RunSettings:
    """The robot's tick loop and camera watch (config key ``run``).

    The robot's tick loop and camera watch (config key ``run``; used by trees.run.robot,
    kept here because that module needs Settings itself).
    """

    tick_hz: float = dataclasses.field(metadata={"range": (20.0, 200.0)})
    camera_wait_s: float = dataclasses.field(metadata={"range": (0.01, 5.0)})
    camera_lost_s: float = dataclasses.field(metadata={"range": (0.05, 60.0)})


@dataclass(frozen=True)
class Settings:
    """Every tunable of corral, grouped as in ``config/default.yaml``."""

    camera: CameraSettings
    detector: DetectorSettings
    survey: SurveySettings
    confirm: ConfirmSettings
    planner: PlannerSettings
    behaviours: BehaviourSettings
    myrio: LinkSettings
    sim: SimSettings
    run: RunSettings
    log: LogSettings
    teleop: TeleopSettings
    calibrate_drive: CalibrateDriveSettings
    calibrate_intake: CalibrateIntakeSettings
    source: str  # the file(s) the settings came from, for start-up reports


def default_path() -> Path:
    """The path of ``config/default.yaml``."""
    return Path(str(resources.files("corral.config").joinpath("default.yaml")))


def _read(path: Path) -> dict[str, Any]:
    data = read_yaml(path, SettingsError)
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise SettingsError(f"{path}: expected a mapping of settings, got {type(data).__name__}")
    return data


RENAMED = {"drive_test": "calibrate_drive"}  # old top-level key → new; the old goes next release


def _renamed(data: dict[str, Any], path: Path) -> dict[str, Any]:
    """``data`` with each renamed key under its new name, and a one-line warning for each."""
    for old, new in RENAMED.items():
        if old in data:
            if new in data:
                raise SettingsError(f"{path}: {old}: renamed {new}, and both are given "
                                    f"(keep {new})")
            print(f"warning: {path}: {old}: renamed {new}; the old name works until the next "
                  "release", file=sys.stderr)
            data = {new if k == old else k: v for k, v in data.items()}
    return data


def _overlay(base: dict[str, Any], user: dict[str, Any], path: Path, prefix: str = "") -> None:
    """Merge ``user`` into ``base`` in place; a key the defaults do not have is an error."""
    for key, value in user.items():
        where = f"{prefix}{key_name(key)}"
        if key not in base:
            known = ", ".join(sorted(map(str, base)))
            raise SettingsError(f"{path}: {where}: unknown key (expected one of: {known})")
        if isinstance(base[key], dict):
            if not isinstance(value, dict):
                raise SettingsError(f"{path}: {where}: expected a mapping, got {value!r}")
            _overlay(base[key], value, path, f"{where}.")
        else:
            base[key] = value


def _describe(tp: Any, meta: typing.Mapping[str, Any]) -> str:
    if "choices" in meta:
        return "one of " + ", ".join(map(str, meta["choices"]))
    if typing.get_origin(tp) is Literal:
        return "one of " + ", ".join(map(str, typing.get_args(tp)))
    name = {float: "a number", int: "an integer", bool: "true or false", str: "a string"}.get(tp)
    if typing.get_origin(tp) is tuple:
        name = "a list of numbers"
    if "range" in meta:
        lo, hi = meta["range"]
        return f"{name} in [{lo}, {hi}]"
    return name or str(tp)


def _scalar(tp: Any, value: Any) -> Any:
    """``value`` as the scalar type ``tp`` (bool, int, float, str), or TypeError."""
    if tp is bool and not isinstance(value, bool):
        raise TypeError
    if tp is int and (isinstance(value, bool) or not isinstance(value, int)):
        raise TypeError
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise TypeError
        return float(value)
    if tp is str and not isinstance(value, str):
        raise TypeError
    return value


def _convert(tp: Any, meta: typing.Mapping[str, Any], value: Any) -> Any:
    """Return ``value`` as ``tp`` or raise TypeError/ValueError; no silent coercion of text."""
    origin = typing.get_origin(tp)
    if origin is Literal:
        if value not in typing.get_args(tp):
            raise ValueError
        return value
    if origin is tuple:
        args = typing.get_args(tp)
        elem = args[0]
        if not isinstance(value, list) or not value:
            raise TypeError
        if Ellipsis not in args and len(value) != len(args):
            raise ValueError  # a fixed-length tuple: a point is [x, y]
        return tuple(_convert(elem, meta, v) for v in value)
    value = _scalar(tp, value)
    if tp is bool:
        return value
    if "choices" in meta and value not in meta["choices"]:
        raise ValueError
    if "range" in meta and not (meta["range"][0] <= value <= meta["range"][1]):
        raise ValueError
    return value


def build(cls: type, data: Any, path: Path, prefix: str = "") -> Any:
    """Build the frozen dataclass ``cls`` from ``data``, checking every field."""
    if not isinstance(data, dict):
        raise SettingsError(f"{path}: {prefix.rstrip('.')}: expected a mapping, got {data!r}")
    hints = typing.get_type_hints(cls)
    kwargs: dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        where = f"{prefix}{f.name}"
        if f.name not in data:
            raise SettingsError(f"{path}: {where}: missing")
        tp, value = hints[f.name], data[f.name]
        if isinstance(tp, type) and dataclasses.is_dataclass(tp):
            kwargs[f.name] = build(tp, value, path, f"{where}.")
            continue
        if isinstance(tp, types.UnionType):
            tp = next(a for a in typing.get_args(tp) if a is not type(None))
        try:
            kwargs[f.name] = _convert(tp, f.metadata, value)
        except (TypeError, ValueError):
            raise SettingsError(
                f"{path}: {where}: expected {_describe(tp, f.metadata)}, got {value!r}"
            ) from None
    extra = set(data) - {f.name for f in dataclasses.fields(cls)}
    if extra:
        raise SettingsError(f"{path}: {prefix}{sorted(map(key_name, extra))[0]}: unknown key")
    try:
        return cls(**kwargs)
    except ValueError as exc:
        raise SettingsError(f"{path}: {prefix.rstrip('.') or cls.__name__}: {exc}") from None


@functools.lru_cache(maxsize=4)
def _defaults(path: Path, mtime_ns: int) -> dict[str, Any]:
    """default.yaml, parsed once per version of the file."""
    return _read(path)


def load_settings(user_file: str | Path | None = None, extra: dict[str, Any] | None = None,
                  extra_source: str | Path = "overlay") -> Settings:
    """Defaults, overlaid with ``user_file`` when given; raises SettingsError on any mistake.

    ``extra`` (a mapping shaped as a config file, named ``extra_source`` in errors) is laid
    over both: ``corral tune``'s trial values.
    """
    base_path = default_path()
    merged = copy.deepcopy(_defaults(base_path, base_path.stat().st_mtime_ns))
    source = str(base_path)
    blame = base_path
    if user_file is not None:
        blame = Path(user_file)
        _overlay(merged, _renamed(_read(blame), blame), blame)
        source = f"{base_path} + {blame}"
    if extra:
        blame = Path(extra_source)
        _overlay(merged, _renamed(copy.deepcopy(extra), blame), blame)
        source = f"{source} + {blame}"
    merged["source"] = source
    return build(Settings, merged, blame)
