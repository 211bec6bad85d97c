"""Release: lift the module, push in, reverse the roller; each for its configured time."""

from __future__ import annotations

from py_trees.common import Status

from behaviours.base import MissionBehaviour
from behaviours.config import ReleaseSettings


class Release(MissionBehaviour):
    """RUNNING through the three timed phases, then SUCCESS with the module still up."""

    stage = "release"

    def __init__(self, release: ReleaseSettings, name: str = "Release") -> None:
        super().__init__(name)
        self.release = release
        self.started = 0.0

    def initialise(self) -> None:
        """Starts the release's clock."""
        self.started = self.now

    def update(self) -> Status:
        """Lifts, pushes in, then reverses the roller, each phase by the clock."""
        release, t = self.release, self.now - self.started
        if t < release.lift_s:
            self.drive(lift=1.0)
            self.feedback_message = "lift"
        elif t < release.lift_s + release.push_s:
            self.drive(forward=release.push_speed, lift=1.0)
            self.feedback_message = "push in"
        elif t < release.lift_s + release.push_s + release.reverse_s:
            self.drive(lift=1.0, roller=1.0)
            self.feedback_message = "reverse the roller"
        else:
            self.drive(lift=1.0)
            self.feedback_message = "released"
            return Status.SUCCESS
        return Status.RUNNING
