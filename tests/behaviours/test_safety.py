"""The safety guard alone (behaviours/safety.py): SafeToMove's freshness and link, Stop."""

from __future__ import annotations

import dataclasses

from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.safety import SafeToMove, Stop
from corral.perception.observation import Observation
from corral.transport.codec import STOP
from tests.behaviour_harness import balls


def test_safe_to_move_needs_fresh_observation_and_link(b, board):
    safe = SafeToMove(b.safety)
    assert board.tick(safe)[0] == Status.SUCCESS
    board.see(stamp=board.now - 0.5)  # half a second old
    assert board.tick(safe)[0] == Status.FAILURE
    board.see()
    board.set(K.LINK_HEALTHY, False)
    assert board.tick(safe)[0] == Status.FAILURE
    board.set(K.LINK_HEALTHY, True)
    board.set(K.OBSERVATION, None)
    assert board.tick(safe)[0] == Status.FAILURE


def test_a_late_frame_is_fresh_by_its_arrival_until_it_is_too_late(b, board):
    """A camera 100 ms late: the frame's age counts from its arrival, not its capture;
    beyond ``max_latency_s`` it is too old to steer by."""
    safe = SafeToMove(b.safety)
    late = Observation(board.now - 0.1, balls([(2.0, 0.0)]), received=board.now)
    board.set(K.OBSERVATION, late)
    assert board.tick(safe)[0] == Status.SUCCESS and "0.10 s late" in safe.feedback_message
    board.set(K.OBSERVATION, dataclasses.replace(late, stamp=board.now - 0.2,
                                                 received=board.now - 0.2))
    assert board.tick(safe)[0] == Status.FAILURE and "old" in safe.feedback_message
    too_late = b.safety.max_latency_s + 0.05
    board.set(K.OBSERVATION, dataclasses.replace(late, stamp=board.now - too_late,
                                                 received=board.now))
    assert board.tick(safe)[0] == Status.FAILURE and "after its capture" in \
        safe.feedback_message


def test_stop_commands_stop_and_keeps_running(board):
    stop = Stop("Stop")
    for _ in range(3):
        status, cmd = board.tick(stop)
        assert status == Status.RUNNING and cmd == STOP
