"""The regression corpus (tests/scenarios/failures/): failures mined from tuning arenas.

Each case is a folder that ``corral bench --failures`` wrote and a person kept: the arena
(scenario.yaml), the robot it failed on (world.yaml: the drawn profile, model perception)
and case.yaml (the post-mortem's class and evidence when it was mined, and where it came
from). Each runs through the whole tree. A case that still fails is a strict expected
failure, so the suite notices the change that fixes it; one that fails must fail as
case.yaml says: as mined, or, once a change moved it, as its ``now`` records (a case fixed
for its class that fails another way), or the post-mortem has changed its mind. A case
whose case.yaml says ``fixed`` (by what) must succeed.
"""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import pytest
import yaml

from corral.sim.scenario import load_scenario
from corral.trees.cli.options import world_overlay
from corral.trees.run.simulate import SimResult, simulate
from corral.trees.settings import load_settings
from corral.trees.tools.postmortem import CLASSES
from tests.files import SCENARIOS

CORPUS = SCENARIOS / "failures"


def _case(folder: Path) -> dict:
    return yaml.safe_load((folder / "case.yaml").read_text())


FIXED = {p.name for p in CORPUS.iterdir() if p.is_dir() and _case(p).get("fixed")}
"""Cases a change has fixed: they must now succeed."""


@functools.cache
def run_case(folder: Path) -> SimResult:
    """The case's mission, as ``corral sim --scenario ... --world ...`` runs it."""
    world, overlay = world_overlay(str(folder / "world.yaml"))
    settings = load_settings(None, overlay, folder / "world.yaml")
    settings = dataclasses.replace(settings, sim=dataclasses.replace(settings.sim, world=world))
    return simulate(settings, load_scenario(folder / "scenario.yaml"))


def _cases() -> list:
    return [pytest.param(folder, id=folder.name, marks=[] if folder.name in FIXED else [
        pytest.mark.xfail(strict=True, reason=f"{_case(folder)['class']}: still fails")])
        for folder in sorted(p for p in CORPUS.iterdir() if p.is_dir())]


def test_the_corpus_has_a_case_of_every_class_found_on_tuning_arenas():
    from corral.sim.scenario import is_tuning_seed

    cases = [_case(p) for p in CORPUS.iterdir() if p.is_dir()]
    assert all(c["class"] in CLASSES and c["class"] != "other" for c in cases)
    assert all(is_tuning_seed(load_scenario(p / "scenario.yaml").seed)
               for p in CORPUS.iterdir() if p.is_dir())
    found = set(yaml.safe_load((CORPUS / "found.yaml").read_text())["classes"])
    assert found <= {c["class"] for c in cases}, "a class found on tuning arenas has no case"


@pytest.mark.parametrize("folder", _cases())
def test_a_mined_failure_now_succeeds(folder):
    result = run_case(folder)
    assert result.summary["success"], result.summary["reason"]


@pytest.mark.parametrize("folder", [p for p in sorted(CORPUS.iterdir())
                                    if p.is_dir() and p.name not in FIXED], ids=lambda p: p.name)
def test_a_mined_failure_that_still_fails_fails_as_it_was_mined(folder):
    """The same run, to the bit, as when it was mined: its class and evidence unchanged (or
    as ``now`` records, once a change moved it). One that succeeds must be marked fixed."""
    result, case = run_case(folder), _case(folder)
    assert not result.summary["success"], "it succeeds now: mark it fixed in its case.yaml"
    now = case.get("now", case)
    assert result.failure is not None
    assert (result.failure.kind, result.failure.evidence) == (now["class"], now["evidence"])
