"""What every mission behaviour shares: its blackboard client, the clock, the command.

What every mission behaviour shares: its blackboard client, the clock, the current
Observation, and writing the one command of the tick.
"""

from __future__ import annotations

import math
from typing import ClassVar

import py_trees
from py_trees.common import Access

from corral.behaviours.blackboard import CLOCK, COMMAND, OBSERVATION, Client
from corral.perception.observation import Observation
from corral.transport.codec import MotionCommand

STAGES = ("survey", "rough turns", "approach", "push", "dodge", "home", "squaring up",
          "release", "search", "stopped")
"""The mission's stages, in the order ``corral bench`` shows where its seconds went."""


def clamp(v: float, limit: float) -> float:
    """``v`` limited to [-limit, limit]."""
    return max(-limit, min(limit, v))


def proportional(error: float, full: float, gain: float, largest: float,
                 least: float = 0.0) -> float:
    """A command closing ``error`` (SI) at ``gain`` per second, on an axis ``full`` fast at 1.

    At most ``largest``, and at least ``least`` (a dead band's worth: smaller would not move
    the wheels); none for no error.
    """
    if error == 0.0:
        return 0.0
    return math.copysign(max(least, min(largest, gain * abs(error) / full)), error)


class MissionBehaviour(py_trees.behaviour.Behaviour):
    """A behaviour of the mission: reads the clock and the Observation.

    Subclasses name the other keys they read and write in ``reads`` and ``writes``; the
    blackboard client registers exactly those. An action (``commands`` true) may also
    write ``/command``; conditions and the data-gathering branch may not.
    """

    reads: tuple[str, ...] = ()
    writes: tuple[str, ...] = ()
    commands: ClassVar[bool] = True
    stage = "other"  # the stage (one of STAGES) whose time a tick running this counts to

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.bb = Client(name=name)  # as attach_blackboard_client, with the quicker client
        self.blackboards.append(self.bb)
        for key in (CLOCK, OBSERVATION, *self.reads):
            self.bb.register_key(key=key, access=Access.READ)
        for key in ((COMMAND,) if self.commands else ()) + tuple(self.writes):
            self.bb.register_key(key=key, access=Access.WRITE)

    @property
    def now(self) -> float:
        """The mission's clock, s (simulated or wall time: the runner's)."""
        return float(self.bb.get(CLOCK))

    @property
    def obs(self) -> Observation:
        """The confirmed Observation of this tick."""
        return self.bb.get(OBSERVATION)

    def drive(self, forward: float = 0.0, left: float = 0.0, turn: float = 0.0,
              roller: float = 0.0, lift: float = 0.0) -> None:
        """Writes this tick's command (all zero: STOP); only actions may."""
        self.bb.set(COMMAND, MotionCommand(forward, left, turn, roller, lift))


class Condition(MissionBehaviour):
    """A condition: SUCCESS or FAILURE within one tick, no state kept, no command."""

    commands = False
