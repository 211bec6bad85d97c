"""Shared fixtures: the default settings, loaded the way the CLI loads them."""

from __future__ import annotations

import dataclasses
import socket

import pytest

from trees.settings import Settings, load_settings


@pytest.fixture(scope="session")
def settings() -> Settings:
    return load_settings()


@pytest.fixture()
def listener():
    """A loopback TCP listener on an ephemeral port, standing in for the myRIO."""
    server = socket.create_server(("127.0.0.1", 0))
    server.settimeout(10)
    yield server
    server.close()


def link_to(settings: Settings, port: int, **changes: float):
    return dataclasses.replace(settings.myrio, host="127.0.0.1", port=port, **changes)
