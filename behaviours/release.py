"""Release: lift the module, push in until the mouth is at the basket, then reverse the roller."""

from __future__ import annotations

from py_trees.common import Status

from corral.behaviours.align_goal import lift_up, lifted_for
from corral.behaviours.base import MissionBehaviour
from corral.behaviours.blackboard import LIFTED_AT, POSE, RELEASING, SENT
from corral.behaviours.settings import ArenaSettings, ReleaseSettings
from corral.perception.geometry import Pose2


class Release(MissionBehaviour):
    """RUNNING through the three phases, then SUCCESS with the module still up.

    The lift phase lasts until the module has been up for ``lift_s``: what the final
    approach already lifted (``/mission/lifted_at``) counts, a break (a STOP) does not.
    Then it pushes in until the body's front is, by the pose, within ``front_within_m`` of
    the basket wall (slow wheels are still running on when the final approach ends, and a
    ball let go there rolls out short of the basket), for at most ``reach_max_s``; then the
    roller reverses for ``reverse_s``, pushing in for its first ``push_s``.
    """

    stage = "release"
    reads = (SENT, LIFTED_AT, POSE)
    writes = (LIFTED_AT, RELEASING)

    def __init__(self, release: ReleaseSettings, arena: ArenaSettings | None = None,
                 name: str = "Release") -> None:
        """``arena``: where the basket wall is and the body's length (None: reverse at once)."""
        super().__init__(name)
        self.release, self.arena = release, arena
        self.lifted: float | None = None  # when the module had been up for lift_s
        self.reached: float | None = None  # when the front was at the basket wall

    def initialise(self) -> None:
        """Starts the release where the lift is; the wall filter lets it in to the basket."""
        self.lifted = self.reached = None
        self.bb.set(RELEASING, True)

    def terminate(self, new_status: Status) -> None:
        """The basket wall is kept off as any wall again, however the release ends."""
        self.bb.set(RELEASING, False)

    def at_wall(self) -> bool:
        """True when the body's front is, by the pose, within ``front_within_m`` of the wall."""
        pose, arena = self.bb.get(POSE), self.arena
        if arena is None or pose is None:
            return True
        front = Pose2(*pose).apply((arena.body_length_m / 2, 0.0))
        return front[0] <= self.release.front_within_m

    def update(self) -> Status:
        """Lifts, pushes in, then reverses the roller, each phase by the clock."""
        release = self.release
        if self.lifted is None and lifted_for(self.bb, self.now) >= release.lift_s:
            self.lifted = self.now
        if self.lifted is None:
            self.drive(lift=lift_up(self.bb, self.now))
            self.feedback_message = "lift"
            return Status.RUNNING
        if self.reached is None and (self.at_wall() or
                                     self.now - self.lifted >= release.reach_max_s):
            self.reached = self.now
        if self.reached is None:
            self.drive(forward=release.push_speed, lift=1.0)
            self.feedback_message = "push in to the basket"
            return Status.RUNNING
        t = self.now - self.reached
        if t < release.push_s:  # the mouth is in the release zone: reverse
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
