"""Release: lift the module, then reverse the roller while pushing in; each for its time."""

from __future__ import annotations

from py_trees.common import Status

from corral.behaviours.align_goal import lift_up, lifted_for
from corral.behaviours.base import MissionBehaviour
from corral.behaviours.blackboard import LIFTED_AT, SENT
from corral.behaviours.settings import ReleaseSettings


class Release(MissionBehaviour):
    """RUNNING through the three phases, then SUCCESS with the module still up.

    The lift phase lasts until the module has been up for ``lift_s``: what the final
    approach already lifted (``/mission/lifted_at``) counts, a break (a STOP) does not.
    Then the roller reverses for ``reverse_s``, pushing in for its first ``push_s``: the
    final approach ends with the mouth inside the release zone, so nothing waits for the
    push-in.
    """

    stage = "release"
    reads = (SENT, LIFTED_AT)
    writes = (LIFTED_AT,)

    def __init__(self, release: ReleaseSettings, name: str = "Release") -> None:
        super().__init__(name)
        self.release = release
        self.lifted: float | None = None  # when the module had been up for lift_s

    def initialise(self) -> None:
        """Starts the release where the lift is."""
        self.lifted = None

    def update(self) -> Status:
        """Lifts, pushes in, then reverses the roller, each phase by the clock."""
        release = self.release
        if self.lifted is None and lifted_for(self.bb, self.now) >= release.lift_s:
            self.lifted = self.now
        if self.lifted is None:
            self.drive(lift=lift_up(self.bb, self.now))
            self.feedback_message = "lift"
            return Status.RUNNING
        t = self.now - self.lifted
        if t < release.push_s:  # the mouth is in the release zone already: reverse at once
            self.drive(forward=release.push_speed, lift=1.0, roller=1.0)
            self.feedback_message = "push in, roller reversed"
        elif t < release.reverse_s:
            self.drive(lift=1.0, roller=1.0)
            self.feedback_message = "reverse the roller"
        else:
            self.drive(lift=1.0)
            self.feedback_message = "released"
            return Status.SUCCESS
        return Status.RUNNING
