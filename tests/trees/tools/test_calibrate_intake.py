"""corral calibrate-intake (trees/tools/calibrate_intake.py): the roller counted by the camera,
on the simulated robot, against the world's own account of every push."""

from __future__ import annotations

import dataclasses

import pytest

from corral.behaviours.algorithms.intake import IntakeBelief
from corral.trees.settings import Settings, load_settings
from corral.trees.tools.calibrate_intake import (
    CalibrateIntakeRun,
    overlay,
    paces,
    run_in_sim,
)
from tests.command import corral


def sim_settings(settings: Settings, world: str, per_band: int = 2) -> Settings:
    """``settings`` in ``world``, model perception, ``per_band`` pushes a band."""
    return dataclasses.replace(
        settings, sim=dataclasses.replace(settings.sim, world=world, perception="model"),
        calibrate_intake=dataclasses.replace(settings.calibrate_intake,
                                             pushes_per_band=per_band))


@pytest.fixture(scope="module")
def harsh_run(settings: Settings) -> CalibrateIntakeRun:
    return run_in_sim(sim_settings(settings, "harsh"), 10001)


def test_every_push_is_counted_as_the_world_saw_its_ball(harsh_run):
    counted = [(p.outcome, truth) for p, truth in zip(harsh_run.pushes, harsh_run.truth,
                                                       strict=True) if p.outcome != "unclear"]
    assert len(counted) == 10  # every push of 5 bands × 2 counted, the lost ones made again
    assert {o for o, _ in counted} == {"in", "refused"}  # this roller refuses fast balls
    assert all(outcome == truth for outcome, truth in counted)


def test_a_roller_that_refuses_fast_balls_is_measured_slower_than_the_prior(harsh_run):
    belief, prior = harsh_run.belief, harsh_run.prior
    top = belief.edges[-1]
    assert belief.reliability(top)[0] < prior.reliability(top)[0] - 0.2
    assert belief.fastest(0.95, 0.5) < prior.fastest(0.95, 0.5)  # the mission pushes slower


def test_the_overlay_is_the_prior_the_mission_then_starts_from(harsh_run, tmp_path):
    path = tmp_path / "intake.yaml"
    path.write_text(overlay(harsh_run))
    loaded = IntakeBelief.prior(load_settings(path).behaviours.intake)
    for edge in loaded.edges:
        assert loaded.reliability(edge)[0] == pytest.approx(
            harsh_run.belief.reliability(edge)[0], abs=1e-3)
    assert sum(loaded.ins) + sum(loaded.outs) == pytest.approx(
        sum(harsh_run.belief.ins) + sum(harsh_run.belief.outs), abs=0.05)


def test_each_band_is_pushed_at_the_pace_the_mission_pushes_in_it(settings):
    for pace, edge in zip(paces(settings), settings.behaviours.intake.bands_mps, strict=True):
        assert pace <= edge
        assert IntakeBelief.prior(settings.behaviours.intake).band(pace) == \
            settings.behaviours.intake.bands_mps.index(edge)


def test_the_command_prints_the_bands_and_refuses_a_missing_folder(tmp_path):
    done = corral("calibrate-intake", "--sim", "--seed", "10003", "--world", "ideal",
                  "--perception", "model", "--out", str(tmp_path / "intake.yaml"))
    assert done.returncode == 0, done.stderr
    bands = [line for line in done.stdout.splitlines() if line.startswith("band up to")]
    assert len(bands) == 5 and all("0 refused" in line for line in bands)  # a perfect roller
    assert "agreed with the world's on 20 of 20" in done.stdout
    assert "prior_taken:" in (tmp_path / "intake.yaml").read_text()
    bad = corral("calibrate-intake", "--sim", "--out", str(tmp_path / "no" / "x.yaml"))
    assert bad.returncode == 2
    assert bad.stderr.strip().splitlines() == [
        f"corral: error: --out {tmp_path / 'no' / 'x.yaml'}: no such folder: {tmp_path / 'no'}"]
