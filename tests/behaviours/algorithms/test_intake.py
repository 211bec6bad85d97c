"""The roller's reliability by speed (behaviours/algorithms/intake.py): a Beta per band."""

from __future__ import annotations

import dataclasses

from corral.behaviours.algorithms.intake import UNDER_EDGE, IntakeBelief


def _belief(settings, **change) -> IntakeBelief:
    return IntakeBelief.prior(dataclasses.replace(settings.behaviours.intake, **change))


def test_the_prior_is_the_configured_chance_with_its_weight(settings):
    b = _belief(settings, bands_mps=(0.2, 0.4), prior_taken=(0.9, 0.5),
                prior_weight=(9.0, 1.0))
    mean, sigma = b.reliability(0.1)
    assert abs(mean - 0.9) < 1e-9 and abs(sigma - (0.9 * 0.1 / 10) ** 0.5) < 1e-9
    assert b.band(0.3) == 1 and b.band(9.0) == 1  # faster than the last edge: the last band


def test_a_refusal_counts_fully_at_its_speed_and_faster_and_less_slower(settings):
    b = _belief(settings, bands_mps=(0.2, 0.4, 0.6), prior_taken=(0.9, 0.9, 0.9),
                prior_weight=(10.0, 10.0, 10.0), spread_mps=0.2)
    after = b.observe(0.4, 0.0)
    assert after.outs[1] - b.outs[1] == 1.0 and after.outs[2] - b.outs[2] == 1.0
    assert abs((after.outs[0] - b.outs[0]) - 0.3679) < 1e-3  # e^-1 one spread slower
    assert after.ins == b.ins


def test_a_ball_taken_in_counts_at_its_speed_and_slower(settings):
    b = _belief(settings, bands_mps=(0.2, 0.4, 0.6), prior_taken=(0.9, 0.9, 0.9),
                prior_weight=(10.0, 10.0, 10.0))
    after = b.observe(0.4, 1.0)
    assert [a - c for a, c in zip(after.ins, b.ins, strict=True)] == [1.0, 1.0, 0.0]


def test_the_push_is_as_fast_as_before_until_a_refusal_then_slower(settings):
    b = _belief(settings, bands_mps=(0.15, 0.25, 0.35, 0.45, 0.55),
                prior_taken=(0.98, 0.98, 0.97, 0.97, 0.97),
                prior_weight=(20.0, 10.0, 4.0, 3.0, 3.0), spread_mps=0.1)
    assert b.fastest(0.95, 0.5) == 0.5  # no refusal seen: full speed
    slower = b.observe(0.5, 0.0).fastest(0.95, 0.5)
    assert slower == 0.25 * UNDER_EDGE


def test_a_take_in_not_seen_refused_is_believed_by_how_often_refusals_go_unseen(settings):
    b = _belief(settings, bands_mps=(0.5,), prior_taken=(0.8,), prior_weight=(10.0,))
    assert abs(b.believed(0.3, 1.0) - 0.8) < 1e-9  # nothing could have been seen
    assert b.believed(0.3, 0.1) > 0.97  # a refused ball would mostly have been seen
