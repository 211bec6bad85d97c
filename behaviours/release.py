"""Release: lift the module, push in until the mouth is at the basket, reverse the roller; look.

Release counts what it held let go; CheckRelease backs off and looks for a ball that
bounced back out.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from corral.behaviours.align_goal import lift_up, lifted_for
from corral.behaviours.base import MissionBehaviour
from corral.behaviours.blackboard import (
    DELIVERED,
    FINAL_LEFT,
    HELD,
    HOMEWARD,
    LIFTED_AT,
    POSE,
    RELEASING,
    SENT,
)
from corral.behaviours.settings import (
    ArenaSettings,
    FetchSettings,
    MemorySettings,
    ReleaseSettings,
)
from corral.behaviours.view import Watch, looks_at
from corral.perception.geometry import Point, Pose2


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
    reads = (SENT, LIFTED_AT, POSE, DELIVERED, HELD)
    writes = (LIFTED_AT, RELEASING, DELIVERED, HELD)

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
            self.bb.set(DELIVERED, self.bb.get(DELIVERED) + len(self.bb.get(HELD)))
            self.bb.set(HELD, ())
            self.feedback_message = "released"
            return Status.SUCCESS
        return Status.RUNNING


class CheckRelease(MissionBehaviour):
    """RUNNING while backing off to look where the mouth let go; SUCCESS if no ball is there.

    A ball let go at the basket may bounce back out onto the floor just in front of it,
    where the camera cannot see from the basket. So the robot backs straight off until the
    place the mouth let go is ``look_from_m`` ahead and watches ``fetch.look_frames``
    frames (``look_s`` at most). A blue ball seen within ``spill_m`` of that place
    spilled: it is no longer counted let go, the robot no longer heads home nor is at the
    basket, and FAILURE sends the delivery round again (the fetch finds the ball the model
    now has on the floor).
    """

    stage = "release"
    reads = (POSE, DELIVERED)
    writes = (DELIVERED, HOMEWARD, FINAL_LEFT)

    def __init__(self, release: ReleaseSettings, fetch: FetchSettings, memory: MemorySettings,
                 arena: ArenaSettings, name: str = "Check the release") -> None:
        super().__init__(name)
        self.release, self.fetch, self.memory, self.arena = release, fetch, memory, arena
        self.place: Point | None = None
        self.began, self.watch = 0.0, Watch()

    def initialise(self) -> None:
        """Looks at where the mouth is now: where it let go."""
        pose = self.bb.get(POSE)
        self.place = None if pose is None else Pose2(*pose).apply((self.arena.mouth_x_m, 0.0))
        self.began, self.watch = self.now, Watch()

    def update(self) -> Status:
        """Backs off and looks; FAILURE when a blue ball lies where the mouth let go."""
        pose, fetch, place = self.bb.get(POSE), self.fetch, self.place
        if pose is None or place is None:
            return Status.SUCCESS
        pose = Pose2(*pose)
        spilled = [b for b in self.obs.blue if math.dist(pose.apply(b.xy), place)
                   <= self.release.spill_m] if self.obs is not None else []
        if spilled:
            self.bb.set(DELIVERED, max(0, self.bb.get(DELIVERED) - len(spilled)))
            self.bb.set(HOMEWARD, False)
            self.bb.set(FINAL_LEFT, None)  # the way back to the basket is driven again
            self.feedback_message = f"{len(spilled)} spilled: fetch again"
            return Status.FAILURE
        looking = looks_at(pose.relative(place), self.release.look_from_m,
                           self.memory.half_fov_deg)
        if self.watch.see(looking, self.obs) >= fetch.look_frames or \
                self.now - self.began > self.release.look_s:
            self.feedback_message = "none spilled"
            return Status.SUCCESS
        self.drive(forward=0.0 if looking else -fetch.check_speed, lift=1.0)
        self.feedback_message = "looking at the basket" if looking else \
            "backing off to look at the basket"
        return Status.RUNNING
