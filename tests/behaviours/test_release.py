"""Release alone (behaviours/release.py): lift, push in, reverse the roller."""

from __future__ import annotations

import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.release import Release
from corral.transport.codec import STOP, MotionCommand


def test_release_counts_the_lift_already_up_and_not_one_broken_by_a_stop(b, board):
    """Lifted during the final approach, the release need not wait for the lift again; a
    STOP in between (the lift came down) makes it wait the whole lift_s."""
    def ticks_to_push(sent):
        board.set(K.LIFTED_AT, board.now - b.release.lift_s)
        board.set(K.SENT, sent)
        release, n = Release(b.release), 0
        while board.tick(release)[1].forward == 0.0:
            n += 1
        return n
    assert ticks_to_push(MotionCommand(forward=1.0, lift=1.0)) == 0
    assert ticks_to_push(STOP) == pytest.approx(b.release.lift_s / board.dt, abs=1.01)


def test_release_lifts_pushes_reverses(b, board):
    release = Release(b.release)
    phases = []
    status = Status.RUNNING
    while status == Status.RUNNING:
        status, cmd = board.tick(release)
        phases.append(cmd)
    assert status == Status.SUCCESS
    assert phases[0] == MotionCommand(lift=1.0)
    lifting = sum(1 for c in phases[:-1] if c == MotionCommand(lift=1.0))  # not "released"
    assert lifting == pytest.approx(b.release.lift_s / board.dt, abs=1.5)
    pushing = [c for c in phases if c.forward > 0]  # pushing in with the roller reversed
    assert pushing and all(c == MotionCommand(forward=b.release.push_speed, lift=1.0,
                                              roller=1.0) for c in pushing)
    assert len(pushing) == pytest.approx(b.release.push_s / board.dt, abs=1.01)
    assert MotionCommand(lift=1.0, roller=1.0) in phases
    reversing = sum(1 for c in phases if c.roller == 1.0)
    assert reversing == pytest.approx(b.release.reverse_s / board.dt, abs=1.01)
