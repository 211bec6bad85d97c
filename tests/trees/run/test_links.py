"""Whole missions over the benches' in-process link and over loopback TCP: the same to the bit."""

from __future__ import annotations

import dataclasses

import pytest

from corral.sim.scenario import generate
from corral.trees.run.simulate import simulate


@pytest.mark.parametrize("world", ["ideal", "realistic", "harsh", "varied"])
def test_a_mission_over_the_local_link_is_the_tcp_mission_to_the_bit(settings, world):
    st = dataclasses.replace(settings, sim=dataclasses.replace(
        settings.sim, world=world, perception="model"))
    for seed in (10001, 10002):
        tcp, local = (simulate(st, generate(seed), link=link) for link in ("tcp", "local"))
        assert local.summary == tcp.summary
        assert local.robot.world.path == tcp.robot.world.path  # every step's pose
        assert local.robot.endpoint.missed == 0 and tcp.robot.endpoint.missed == 0
