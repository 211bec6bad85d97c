"""What every mission behaviour shares: its blackboard client, the clock, the current
Observation, and writing the one command of the tick."""

from __future__ import annotations

import py_trees
from py_trees.common import Access

from behaviours.blackboard import CLOCK, COMMAND, OBSERVATION
from perception.observation import Observation
from transport.codec import MotionCommand


def clamp(v: float, limit: float) -> float:
    return max(-limit, min(limit, v))


class MissionBehaviour(py_trees.behaviour.Behaviour):
    """A behaviour that reads the clock and the Observation and may write ``/command``;
    subclasses name the other keys they read and write."""

    reads: tuple[str, ...] = ()
    writes: tuple[str, ...] = ()

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.bb = self.attach_blackboard_client(name=name)
        for key in (CLOCK, OBSERVATION, *self.reads):
            self.bb.register_key(key=key, access=Access.READ)
        for key in (COMMAND, *self.writes):
            self.bb.register_key(key=key, access=Access.WRITE)

    @property
    def now(self) -> float:
        return float(self.bb.get(CLOCK))

    @property
    def obs(self) -> Observation:
        return self.bb.get(OBSERVATION)

    def drive(self, forward: float = 0.0, left: float = 0.0, turn: float = 0.0,
              roller: float = 0.0, lift: float = 0.0) -> None:
        self.bb.set(COMMAND, MotionCommand(forward, left, turn, roller, lift))
