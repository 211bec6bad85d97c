"""The safety guard's parts: is it safe to move, and the Stop that holds everything else."""

from __future__ import annotations

import py_trees
from py_trees.common import Status

from corral.behaviours.base import Condition, MissionBehaviour
from corral.behaviours.blackboard import LINK_HEALTHY
from corral.behaviours.settings import SafetySettings


class SafeToMove(Condition):
    """SUCCESS while the Observation is fresh and the myRIO link is up; when in doubt, FAILURE."""

    reads = (LINK_HEALTHY,)

    def __init__(self, safety: SafetySettings, name: str = "Fresh observation, link up?") -> None:
        super().__init__(name)
        self.safety = safety

    def update(self) -> Status:
        """SUCCESS while the observation is fresh, on time, and the link is up."""
        obs = self.obs
        if obs is None:
            self.feedback_message = "no observation yet"
            return Status.FAILURE
        if not self.bb.get(LINK_HEALTHY):
            self.feedback_message = "myRIO link down"
            return Status.FAILURE
        age, late = self.now - obs.arrival, obs.arrival - obs.stamp
        if not 0.0 <= age <= self.safety.max_observation_age_s:
            self.feedback_message = f"observation {age:.2f} s old"
            return Status.FAILURE
        if late > self.safety.max_latency_s:
            self.feedback_message = f"frame arrived {late:.2f} s after its capture"
            return Status.FAILURE
        self.feedback_message = f"observation {age:.2f} s old, {late:.2f} s late"
        return Status.SUCCESS


class Stop(MissionBehaviour):
    """Commands STOP and keeps RUNNING, so the branches below it are halted.

    ``why``, the guard's condition, gives the reason it shows ("observation 0.31 s old").
    """

    stage = "stopped"

    def __init__(self, name: str = "Stop", why: py_trees.behaviour.Behaviour | None = None
                 ) -> None:
        super().__init__(name)
        self.why = why

    def update(self) -> Status:
        """Holds the robot still, saying why."""
        self.drive()
        reason = "" if self.why is None else self.why.feedback_message
        self.feedback_message = f"stopped: {reason}" if reason else "holding the robot still"
        return Status.RUNNING
