"""BallDone: whether a planned stage needs more work."""

from __future__ import annotations

from py_trees.common import Status

from corral.behaviours.base import Condition
from corral.behaviours.blackboard import COLLECTED, PLAN, SKIPPED
from corral.behaviours.plan import stage_done


class BallDone(Condition):
    """SUCCESS when stage ``index`` needs no more work (see :func:`stage_done`)."""

    reads = (PLAN, COLLECTED, SKIPPED)

    def __init__(self, index: int) -> None:
        super().__init__(f"Ball {index + 1} done?")
        self.index = index

    def update(self) -> Status:
        """SUCCESS when this stage needs no more work."""
        done = stage_done(self.bb.get(PLAN), self.index, self.bb.get(COLLECTED),
                          self.bb.get(SKIPPED))
        return Status.SUCCESS if done else Status.FAILURE
