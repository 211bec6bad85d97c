"""The options several commands share, and what they mean: settings, worlds, ports, addresses.

A command's own options are declared in its module (trees/cli/<command>.py); these are
declared once so that they read, and fail, the same in every command: every ``--port`` and
``HOST:PORT`` is checked here, so a bad one is the same one line everywhere.
"""

from __future__ import annotations

import argparse
import sys

from corral.transport.client import LinkSettings
from corral.trees.settings import Settings, SettingsError, load_settings
from corral.trees.tools.distributed import LOCAL

WORLDS = ("ideal", "realistic", "harsh", "fitted", "varied")  # sim.worlds, by name
WORLD_HELP = ("how the simulated robot and camera err: " + ", ".join(WORLDS) +
              " (sim.worlds), or a world file that corral fit-world wrote")


def add_config(p: argparse.ArgumentParser) -> None:
    """``--config FILE``: the user's overlay on config/default.yaml."""
    p.add_argument("--config", metavar="FILE",
                   help="YAML overlaid on config/default.yaml (only the keys it changes)")


def add_myrio(p: argparse.ArgumentParser) -> None:
    """``--myrio HOST:PORT``: the myRIO's address over the configured one."""
    p.add_argument("--myrio", metavar="HOST:PORT", help="the myRIO's address (overrides "
                   "myrio.host and myrio.port)")


def add_live_host(p: argparse.ArgumentParser) -> None:
    """``--live-host ADDRESS``: where ``--live`` serves, when not loopback."""
    p.add_argument("--live-host", metavar="ADDRESS",
                   help="with --live: serve on this address of the robot's PC instead of "
                        "loopback, so a laptop on its network can watch (read-only; anyone "
                        "on that network can)")


def add_ray(p: argparse.ArgumentParser) -> None:
    """``--ray [ADDRESS]``: the missions as Ray tasks (the optional scale extra)."""
    p.add_argument("--ray", nargs="?", const=LOCAL, metavar="ADDRESS",
                   help="run each mission as a Ray task: alone, on a Ray started here; "
                        "ADDRESS: an existing cluster (auto inside one, HEAD:6379, or "
                        "ray://HEAD:10001). Needs pip install -e '.[scale]'")


def world_overlay(world: str) -> tuple[str, dict[str, object] | None]:
    """``--world``'s world name and, for a world file (corral fit-world), its overlay.

    A one-line SettingsError for anything else.
    """
    from pathlib import Path

    from corral.config import read_yaml

    if world in WORLDS:
        return world, None
    path = Path(world)
    if not path.is_file():
        raise SettingsError(f"--world: expected one of {', '.join(WORLDS)} or a world file "
                            f"written by corral fit-world, got {world!r}")
    data = read_yaml(path, SettingsError)
    fitted = data.get("sim", {}).get("worlds", {}).get("fitted") \
        if isinstance(data, dict) and isinstance(data.get("sim"), dict) \
        and isinstance(data["sim"].get("worlds"), dict) else None
    if not isinstance(fitted, dict):
        raise SettingsError(f"{path}: sim.worlds.fitted: missing (expected a world file "
                            "written by corral fit-world)")
    return "fitted", data


def settings_from(args: argparse.Namespace) -> Settings:
    """The settings: config/default.yaml with the ``--config`` overlay, if any.

    A ``--world`` world file is laid over both.
    """
    world = getattr(args, "world", None)
    overlay = world_overlay(world)[1] if world else None
    return load_settings(getattr(args, "config", None), overlay, world or "overlay")


def with_overrides(settings: Settings, args: argparse.Namespace) -> Settings:
    """``settings`` with the command line's ``--planner``, ``--perception`` and ``--world``."""
    import dataclasses

    replace = dataclasses.replace
    if getattr(args, "planner", None):
        settings = replace(settings, planner=replace(settings.planner, mode=args.planner))
    if getattr(args, "perception", None):
        settings = replace(settings, sim=replace(settings.sim, perception=args.perception))
    if getattr(args, "world", None):
        world = world_overlay(args.world)[0]
        settings = replace(settings, sim=replace(settings.sim, world=world))
    return settings


def _is_port(text: str, low: int) -> bool:
    return text.isdigit() and low <= int(text) <= 65535


def port_number(option: str, value: int | str, any_port: bool = False) -> int:
    """A TCP port given on the command line, or a one-line SettingsError naming the option.

    A TCP port given on the command line, or a one-line SettingsError naming the option
    (``any_port``: 0 asks for any free one). Every ``--port`` and ``HOST:PORT`` is checked
    by :func:`_is_port`.
    """
    low, text = (0 if any_port else 1), str(value)
    if not _is_port(text, low):
        raise SettingsError(f"{option}: expected a port in {low}-65535, got {text!r}")
    return int(text)


def parse_address(text: str, option: str = "--myrio") -> tuple[str, int]:
    """``HOST:PORT`` → (host, port), or a one-line SettingsError naming the value."""
    host, sep, port = text.rpartition(":")
    if not sep or not host or not _is_port(port, 1):
        raise SettingsError(f"{option}: expected HOST:PORT with a port in 1-65535, got {text!r}")
    return host.strip("[]"), int(port)


def link_from(settings: Settings, args: argparse.Namespace) -> LinkSettings:
    """The myRIO link from the settings, with ``--myrio HOST:PORT`` over it."""
    import dataclasses

    if not args.myrio:
        return settings.myrio
    host, port = parse_address(args.myrio)
    return dataclasses.replace(settings.myrio, host=host, port=port)


def live_host(args: argparse.Namespace) -> str:
    """Where ``--live`` serves: loopback, or ``--live-host ADDRESS`` with a one-line warning.

    The address must be one of this machine's (it is bound, not reached).
    """
    import ipaddress
    import socket

    host = getattr(args, "live_host", None)
    if host is None:
        return "127.0.0.1"
    if not getattr(args, "live", False):
        raise SettingsError("--live-host: goes with --live (where to serve the live view)")
    try:
        ipaddress.ip_address(host)
    except ValueError:
        raise SettingsError(f"--live-host: expected an IP address of this machine, got "
                            f"{host!r}") from None
    try:
        with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET) as probe:
            probe.bind((host, 0))
    except OSError as exc:
        raise SettingsError(f"--live-host {host}: not an address of this machine "
                            f"({exc.strerror})") from None
    print(f"warning: --live-host {host}: anyone on that network can watch this run "
          "(read-only)", file=sys.stderr, flush=True)
    return host

