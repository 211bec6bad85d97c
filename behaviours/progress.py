"""The mission's progress: conditions on what is done and held, and the turn for home.

BallDone says a planned stage needs no more work; BlueInView whether a fetch's reflexes
have a ball to act on; AllHeld whether every expected ball is held (or home is decided),
and Homeward records that decision, so a halt that restarts the run does not send the
robot fetching again from the basket.
"""

from __future__ import annotations

from py_trees.common import Status

from corral.behaviours.base import Condition, MissionBehaviour
from corral.behaviours.blackboard import (
    COLLECTED,
    DELIVERED,
    HELD,
    HOMEWARD,
    PLAN,
    PUSHING,
    SKIPPED,
)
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


class BlueInView(Condition):
    """SUCCESS when a blue ball is in view, or one is being pushed in.

    Fetching, the reflexes act only then (a push goes on blind, the ball too near to be seen).
    """

    reads = (PUSHING,)

    def __init__(self, name: str = "Blue ball in view?") -> None:
        super().__init__(name)

    def update(self) -> Status:
        """SUCCESS when this tick's Observation shows a blue ball, or a push is under way."""
        seen = self.obs is not None and bool(self.obs.blue)
        return Status.SUCCESS if seen or self.bb.get(PUSHING) else Status.FAILURE


class Homeward(MissionBehaviour):
    """SUCCESS at once; writes ``/mission/homeward``: the fetch is over, home is next."""

    commands = False  # records a decision: never moves the robot
    writes = (HOMEWARD,)

    def __init__(self, name: str = "Homeward") -> None:
        super().__init__(name)

    def update(self) -> Status:
        """Marks the decision made."""
        self.bb.set(HOMEWARD, True)
        return Status.SUCCESS


class AllHeld(Condition):
    """SUCCESS when every expected ball is held or let go, or the robot already heads home."""

    reads = (HELD, HOMEWARD, DELIVERED)

    def __init__(self, expected: int, name: str = "Every ball held?") -> None:
        super().__init__(name)
        self.expected = expected

    def update(self) -> Status:
        """SUCCESS when ``/mission/held`` has every ball."""
        held = len(self.bb.get(HELD)) + self.bb.get(DELIVERED)
        self.feedback_message = f"{held} of {self.expected} held or let go"
        return Status.SUCCESS if held >= self.expected or self.bb.get(HOMEWARD) else \
            Status.FAILURE
