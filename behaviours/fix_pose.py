"""FixPose: when the pose is too unsure to pass red balls and walls safely, look first.

The gaps to red balls and walls grow with the pose's σ (MarginSettings), up to a cap;
beyond it a wider gap would shut every way, and driving on would be guessing. So a leg
whose pose is that unsure, with a red ball or a wall within ``near_m``, first turns on the
spot toward the basket (its two green balls fix the pose alone), on past it the same way
round (with the basket out of range it had dithered about its bearing for 11 s: a varied
robot, arena 11852), until a fix brings σ down,
or it has turned ``look_deg`` (the angle by the pose, not the time); then the leg goes on
either way, and the pose must grow by ``again_factor`` before it looks again. In the open,
an unsure pose costs nothing yet: the leg drives on, and the landmarks it meets fix it.
"""

from __future__ import annotations

import math

from py_trees.common import Status

from corral.behaviours.base import MissionBehaviour
from corral.behaviours.blackboard import POSE, POSE_COV, PUSHING, RED_MEMORY
from corral.behaviours.settings import ArenaSettings, FixPoseSettings
from corral.perception.geometry import Pose2, sigma_max, wrap


class FixPose(MissionBehaviour):
    """RUNNING while turning to find landmarks; FAILURE (the leg drives) when sure enough."""

    stage = "search"
    reads = (POSE, POSE_COV, RED_MEMORY, PUSHING)

    def __init__(self, fix: FixPoseSettings, arena: ArenaSettings, tag: str,
                 turn_rate: float) -> None:
        """``turn_rate``: rad/s at ``fix.turn_speed`` (the drive's calibration).

        A look that has not turned ``look_deg`` in twice the time that takes is not turning
        (the body is held), and ends.
        """
        super().__init__(f"Fix the pose {tag}")
        self.fix, self.arena, self.rate = fix, arena, turn_rate
        self.basket = arena.basket
        self.turned, self.last, self.began = 0.0, 0.0, 0.0  # rad turned, last yaw, when
        self.looking = False
        self.sense = 1.0  # the look's way round: +1 counter-clockwise
        self.looked_at: float | None = None  # σ when it last gave up looking, m

    def needed(self, sigma: float) -> bool:
        """True when σ is past the limit (and grown well past where it last gave up)."""
        if sigma <= self.fix.lost_m:
            self.looked_at = None
            return False
        return self.looked_at is None or sigma > self.looked_at * self.fix.again_factor

    def near(self, pose: Pose2) -> bool:
        """True with a red ball, or a wall by the pose, within ``near_m`` of the body."""
        arena, reach = self.arena, self.fix.near_m + self.arena.body_length_m / 2
        half = arena.width_m / 2
        walls = min(pose.x, arena.length_m - pose.x, half - pose.y, half + pose.y)
        return walls < reach or any(math.hypot(*r) < reach for r in self.bb.get(RED_MEMORY))

    def busy(self) -> bool:
        """True when a look would not change the plan: what the camera sees now steers.

        A blue ball in view within ``busy_m`` (the approach to it needs no pose), or a green
        ball in view (the basket's pair fixes the pose by itself).
        """
        obs = self.obs
        return obs is not None and (bool(obs.green) or any(
            b.range <= self.fix.busy_m for b in obs.blue))

    def update(self) -> Status:
        """Turns toward the basket while σ is over ``found_m``; FAILURE when not needed."""
        pose, sigma = self.bb.get(POSE), sigma_max(self.bb.get(POSE_COV))
        near_red = any(math.hypot(*r) < self.arena.sweep_clear_m
                       for r in self.bb.get(RED_MEMORY))
        if self.busy():  # not now, nor again until σ has grown (no look and search in turns)
            if self.looking or self.needed(sigma):
                self.looked_at = sigma
            self.looking = False
            return Status.FAILURE
        if pose is None or self.bb.get(PUSHING) or near_red or not (
                self.looking or self.needed(sigma) and self.near(Pose2(*pose))):
            self.looking = False
            return Status.FAILURE
        if not self.looking:  # the way round toward the basket, kept for the whole look
            self.looking, self.turned, self.last, self.began = True, 0.0, pose[2], self.now
            rel = Pose2(*pose).relative(self.basket)  # (chosen each tick, it dithered)
            self.sense = math.copysign(1.0, math.atan2(rel[1], rel[0]))
        self.turned += abs(wrap(pose[2] - self.last))  # the angle turned, by the pose
        self.last = pose[2]
        look = math.radians(self.fix.look_deg)
        stalled = self.now - self.began > 2.0 * look / self.rate  # twice its time: not turning
        if sigma <= self.fix.found_m or self.turned >= look or stalled:
            if sigma > self.fix.found_m:
                self.looked_at = sigma  # none in view: go on, and do not look again at once
            self.looking = False
            return Status.FAILURE
        self.drive(turn=self.sense * self.fix.turn_speed)
        self.feedback_message = f"σ {sigma:.2f} m: looking for landmarks"
        return Status.RUNNING
