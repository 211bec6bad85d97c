"""The layouts that break reflexes (tests/scenarios/hard/), each through the whole tree in
the realistic world: every one must succeed, each within 45 s, the robustness issue's goal.
A layout that still misses it is a strict expected failure, so the suite notices when it
starts passing."""

from __future__ import annotations

import dataclasses

import pytest

from corral.sim.scenario import load_scenario
from corral.trees.run.simulate import simulate
from tests.files import SCENARIOS

HARD = SCENARIOS / "hard"
GOAL_S = 45.0  # the goal for each hard arena
MISSES: dict[tuple[str, str], str] = {}  # (layout, perception) still over the goal: why


def _cases() -> list:
    cases = []
    for path in sorted(HARD.glob("*.yaml")):
        for perception in ("model", "render"):
            why = MISSES.get((path.stem, perception))
            marks = [pytest.mark.xfail(strict=True, reason=why)] if why else []
            cases.append(pytest.param(path, perception, id=f"{path.stem}-{perception}",
                                      marks=marks))
    return cases


def test_every_hard_layout_is_a_legal_scenario_apart_from_the_tuning_set():
    names = {load_scenario(p).name for p in HARD.glob("*.yaml")}
    assert names == {"red_screen", "reds_hug_a_blue", "blues_at_the_walls",
                     "blues_in_line_behind_a_red", "red_at_the_basket"}
    assert not (HARD.parent / "red_screen.yaml").exists()  # the bound's tests glob that folder


@pytest.mark.parametrize(("path", "perception"), _cases())
def test_a_hard_layout_succeeds_in_the_realistic_world_within_the_goal(settings, path,
                                                                        perception):
    st = dataclasses.replace(settings, sim=dataclasses.replace(
        settings.sim, world="realistic", perception=perception))
    s = simulate(st, load_scenario(path)).summary
    assert s["success"] and s["blue_delivered"] == 3 and s["red_touched"] == 0, s
    assert s["time_s"] <= GOAL_S, s
