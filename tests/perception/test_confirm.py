"""Confirming balls over frames (perception/confirm.py)."""

from __future__ import annotations

import pytest


def _frame(k, blue=()):
    from corral.perception.observation import Observation
    from tests.behaviour_harness import balls
    return Observation(k / 30, balls(blue), frame=k)


@pytest.mark.parametrize(("sightings", "confirmed"), [
    ([True], False),                  # one frame: a blob, not yet a ball
    ([True, True], True),             # two running
    ([True, False, True], True),      # seen, missed, seen: as the docstring says
    ([True, False, False, True], False),  # two misses in a row: the track was dropped
])
def test_confirm_counts_matched_frames_with_one_miss_allowed(settings, sightings, confirmed):
    from corral.perception.confirm import Confirmer
    confirm = Confirmer(settings.confirm)
    out = None
    for k, seen in enumerate(sightings):
        out = confirm.update(_frame(k, [(1.5, 0.2)] if seen else []), (0.0, 0.0, 0.0))
    assert bool(out.blue) == confirmed
