"""The safety guard's parts: is it safe to move, and the Stop that holds everything else."""

from __future__ import annotations

from py_trees.common import Status

from behaviours.base import MissionBehaviour
from behaviours.blackboard import LINK_HEALTHY
from behaviours.config import SafetySettings


class SafeToMove(MissionBehaviour):
    """SUCCESS while the Observation is fresh and the myRIO link is up; when in doubt, FAILURE."""

    reads = (LINK_HEALTHY,)

    def __init__(self, s: SafetySettings, name: str = "Fresh observation, link up?") -> None:
        super().__init__(name)
        self.s = s

    def update(self) -> Status:
        obs = self.obs
        if obs is None or not self.bb.get(LINK_HEALTHY):
            return Status.FAILURE
        age = self.now - obs.stamp
        return Status.SUCCESS if 0.0 <= age <= self.s.max_observation_age_s else Status.FAILURE


class Stop(MissionBehaviour):
    """Commands STOP and keeps RUNNING, so the branches below it are halted."""

    def update(self) -> Status:
        self.drive()
        return Status.RUNNING
