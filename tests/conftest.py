"""Shared fixtures: the default settings, loaded the way the CLI loads them."""

from __future__ import annotations

import dataclasses
import os
import socket

import pytest

from corral.sim.scenario import TUNING_ONLY

# The evaluation protocol: tests never run evaluation arenas (seeds 1000-1999); subprocesses
# and worker processes inherit this, and generate() refuses them.
os.environ[TUNING_ONLY] = "1"

from corral.trees.settings import Settings, load_settings


@pytest.fixture(scope="session")
def settings() -> Settings:
    return load_settings()


@pytest.fixture()
def b(settings: Settings):
    """The behaviours' settings, the section every behaviour test builds from."""
    return settings.behaviours


@pytest.fixture()
def board():
    """A fresh blackboard the test writes, with its own clock (tests/behaviour_harness.py)."""
    from tests.behaviour_harness import Board
    return Board()


@pytest.fixture()
def listener():
    """A loopback TCP listener on an ephemeral port, standing in for the myRIO."""
    server = socket.create_server(("127.0.0.1", 0))
    server.settimeout(10)
    yield server
    server.close()


def link_to(settings: Settings, port: int, **changes: float):
    return dataclasses.replace(settings.myrio, host="127.0.0.1", port=port, **changes)
