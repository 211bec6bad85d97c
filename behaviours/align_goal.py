"""AlignToGoal: square up on the two green balls, then the final approach.

AlignToGoal: the 2019 robot's three phases — head for the farther green ball, square up
and centre between the two, then the final approach to 0.30 m.
"""

from __future__ import annotations

import math

import py_trees
from py_trees.common import Status

from corral.behaviours.base import Condition, MissionBehaviour, clamp
from corral.behaviours.blackboard import (
    DRIVE_GAINS,
    FINAL_LEFT,
    LIFTED_AT,
    POSE,
    RESPONSE_ERROR,
    SENT,
)
from corral.behaviours.drive import DriveCalibration
from corral.behaviours.settings import AlignSettings, ArenaSettings
from corral.perception.geometry import to_frame
from corral.perception.observation import Ball


class AlignToGoal(MissionBehaviour):
    """RUNNING while approaching the basket; SUCCESS when the final approach is done.

    RUNNING while approaching, SUCCESS when the final approach is done, FAILURE when no
    green ball is seen (BackOff or SearchGoal acts). With one green ball in view it turns
    to where the middle must be (:meth:`middle_beside`), closing in from beyond the
    hand-off and backing up from nearer (the other one may be under the camera's view).
    The final approach is timed from the green balls while both are in view, then open
    loop (they leave the image before the mouth reaches the basket) at the learned forward
    gain; the time it has left is kept in ``/mission/final_left``, so a halted approach
    resumes. Its last ``lift_before_s`` lift the module, so the release finds it up.
    """

    stage = "home"
    reads = (FINAL_LEFT, DRIVE_GAINS, POSE, SENT, LIFTED_AT, RESPONSE_ERROR)
    writes = (FINAL_LEFT, LIFTED_AT)

    def __init__(self, align: AlignSettings, drive: DriveCalibration, arena: ArenaSettings,
                 name: str = "AlignToGoal") -> None:
        super().__init__(name)
        self.align, self.cal, self.arena = align, drive, arena
        self.final_until: float | None = None

    def initialise(self) -> None:
        """Resumes a final approach that a halt interrupted."""
        left = self.bb.get(FINAL_LEFT)
        self.final_until = None if left is None else self.now + left

    def final_time(self, ahead_m: float) -> float:
        """When the final approach must stop, with the green balls' middle ``ahead_m`` ahead.

        When the final approach must stop, with the green balls' middle ``ahead_m`` ahead
        now: at the learned forward gain, less the drive's run-on after the stop.
        """
        align, cal = self.align, self.cal
        speed = align.approach_speed * cal.forward_full_mps * self.bb.get(DRIVE_GAINS)[0]
        return self.now + max(0.0, ahead_m - align.final_range_m) / speed - \
            cal.run_on_s(self.bb.get(RESPONSE_ERROR))

    def middle_beside(self, seen: tuple[float, float]) -> tuple[float, float]:
        """Where the basket's middle is, given one green ball seen at ``seen`` (robot frame).

        Which of the two it is, the pose tells (the one it puts nearer there); without a
        pose, the one on the left is taken for the left one.
        """
        a, pose = self.arena, self.bb.get(POSE)
        half = a.green_half_spacing_m
        if pose is None:
            return (seen[0], seen[1] - half if seen[1] > 0 else seen[1] + half)
        at = [to_frame((a.green_x_m, y), pose[:2], pose[2]) for y in (half, -half)]
        this = min(at, key=lambda p: math.dist(p, seen))
        other = at[1] if this is at[0] else at[0]
        return (seen[0] + (other[0] - this[0]) / 2, seen[1] + (other[1] - this[1]) / 2)

    def update(self) -> Status:
        """Heads for, squares up on, or drives the final approach to the green balls."""
        align = self.align
        greens = sorted(self.obs.green, key=lambda b: -b.y)  # left first
        distant = bool(greens) and sum(b.x for b in greens) / len(greens) > align.far_m
        self.stage = "home" if self.final_until is None and distant else "squaring up"
        if self.final_until is not None:
            turn = strafe = 0.0
            if len(greens) == 2:  # still in view: the rest of the approach from what is seen,
                self.final_until = self.final_time((greens[0].x + greens[1].x) / 2)
                turn, strafe = self.square_up(greens[0], greens[-1])  # kept square on the way
            time_left = max(0.0, self.final_until - self.now)
            self.bb.set(FINAL_LEFT, time_left)
            lift = lift_up(self.bb, self.now) if time_left <= align.lift_before_s else 0.0
            if time_left <= 0.0:
                self.drive(lift=lift)
                return Status.SUCCESS
            self.drive(forward=align.approach_speed, turn=turn, left=strafe, lift=lift)
            return Status.RUNNING
        if not greens:
            return Status.FAILURE
        if len(greens) == 1:  # aim beside it, where the middle of the basket must be
            g = greens[0]
            mid = self.middle_beside(g.xy)
            # nearer than the hand-off the other one may be under the view: back up a little;
            # in the band, turn toward the middle, and once facing it (the other still
            # unseen: it is at the image's edge) back up too
            bearing = math.atan2(mid[1], mid[0])
            facing = abs(bearing) <= math.radians(align.square_tolerance_deg)
            forward = align.approach_speed if g.x > align.handoff_m else \
                -align.approach_speed if g.x < align.handoff_m - align.back_band_m or facing \
                else 0.0
            self.drive(forward=forward, turn=clamp(align.turn_gain * bearing, align.max_turn))
            self.feedback_message = "one green ball"
            return Status.RUNNING
        left, right = greens[0], greens[-1]
        mid = ((left.x + right.x) / 2, (left.y + right.y) / 2)
        if mid[0] > align.far_m:
            forward, strafe = self.toward_square(left, right)
            self.drive(forward=forward, left=strafe,
                       turn=clamp(align.turn_gain * math.atan2(mid[1], mid[0]), align.max_turn))
            self.feedback_message = "far: toward the square hand-off, facing the basket"
            return Status.RUNNING
        skew = skew_of(left, right)
        square = abs(skew) <= math.radians(align.square_tolerance_deg)
        centred = abs(mid[1]) <= align.centre_tolerance_m
        turn, strafe = self.square_up(left, right)
        if mid[0] <= align.handoff_m and square and centred or self.in_time(mid, skew):
            self.final_until = self.final_time(mid[0])  # squared, or squaring on the way in
            self.bb.set(FINAL_LEFT, max(0.0, self.final_until - self.now))
            self.drive(forward=align.approach_speed, turn=turn, left=strafe)
            self.feedback_message = f"final approach {mid[0] - align.final_range_m:.2f} m"
            return Status.RUNNING
        self.drive(forward=align.approach_speed if mid[0] > align.handoff_m else 0.0,
                   turn=turn, left=strafe)
        self.feedback_message = f"square {math.degrees(skew):+.1f}°, centre {mid[1]:+.2f} m"
        return Status.RUNNING

    def toward_square(self, left: Ball, right: Ball) -> tuple[float, float]:
        """The (forward, left) command toward the square hand-off, robot frame.

        The point ``handoff_m`` out from the green balls' middle along their line's normal:
        reached facing the middle, the body is square and centred. The way is kept within
        ``far_within_deg`` of the heading (where the camera sees what is in it), and the
        larger axis at ``far_speed`` (off the heading the drive is faster).
        """
        align = self.align
        dx, dy = left.x - right.x, left.y - right.y
        n = math.hypot(dx, dy) or 1.0
        mx, my = (left.x + right.x) / 2, (left.y + right.y) / 2
        px, py = mx + align.handoff_m * -dy / n, my + align.handoff_m * dx / n
        px = max(px, 1e-9)
        py = clamp(py, px * math.tan(math.radians(align.far_within_deg)))
        scale = align.far_speed / max(px, abs(py))
        return px * scale, py * scale

    def square_up(self, left: Ball, right: Ball) -> tuple[float, float]:
        """The (turn, left) commands that square up and centre on the two green balls."""
        align = self.align
        return (clamp(-align.turn_gain * skew_of(left, right), align.max_turn),
                clamp(align.lateral_gain_per_m * (left.y + right.y) / 2, align.max_lateral))

    def in_time(self, mid: tuple[float, float], skew: float) -> bool:
        """Whether squaring up can go on while closing in: done in time, it needs no stop.

        True when ``square_on_way`` of the time left before the green balls leave the view
        (``seen_to_m``, less the run-on were it to stop), at the approach's speed, would turn
        out the skew at ``max_turn`` and strafe out the offset at ``max_lateral`` (each
        beyond its tolerance), at the learned gains. Else it stops to square up in view.
        """
        align, cal, gains = self.align, self.cal, self.bb.get(DRIVE_GAINS)
        speed = align.approach_speed * cal.forward_full_mps * gains[0]
        room = mid[0] - align.seen_to_m - speed * cal.run_on_s(self.bb.get(RESPONSE_ERROR))
        left_s = align.square_on_way * max(0.0, room) / speed
        turn_s = settle_s(abs(skew), math.radians(align.square_tolerance_deg), align.turn_gain,
                          align.max_turn, math.radians(cal.turn_full_deg_s) * gains[2])
        strafe_s = settle_s(abs(mid[1]), align.centre_tolerance_m, align.lateral_gain_per_m,
                            align.max_lateral, cal.lateral_full_mps * gains[1])
        return max(turn_s, strafe_s) < left_s


def skew_of(left: Ball, right: Ball) -> float:
    """How far the green balls' line is turned from square to the heading, rad (0: square)."""
    return math.atan2(left.x - right.x, left.y - right.y)


def settle_s(error: float, tolerance: float, gain: float, cap: float, full: float) -> float:
    """How long a proportional correction takes to bring ``error`` within ``tolerance``, s.

    The command is ``gain`` × error up to ``cap`` (a fraction of ``full``, the axis's speed
    at command 1): at the cap the error falls steadily, below it exponentially.
    """
    if error <= tolerance:
        return 0.0
    if gain <= 0.0 or cap <= 0.0:
        return math.inf
    knee = max(tolerance, cap / gain)  # below this error the command is under the cap
    rate = gain * full  # 1/s: the exponential fall's rate
    return max(0.0, error - knee) / (cap * full) + math.log(min(error, knee) / tolerance) / rate


def lift_up(bb: py_trees.blackboard.Client, now: float) -> float:
    """The lift command 1.0, and ``/mission/lifted_at`` kept: now, if it was down last tick."""
    if bb.get(SENT).lift < 0.5 or bb.get(LIFTED_AT) is None:
        bb.set(LIFTED_AT, now)
    return 1.0


def lifted_for(bb: py_trees.blackboard.Client, now: float) -> float:
    """How long the lift has been up without a break, s (0 when the last command was down)."""
    since = bb.get(LIFTED_AT)
    return 0.0 if since is None or bb.get(SENT).lift < 0.5 else now - since


class AtBasket(Condition):
    """SUCCESS once the final approach to the basket has been driven to its end."""

    reads = (FINAL_LEFT,)

    def __init__(self, name: str = "At the basket?") -> None:
        super().__init__(name)

    def update(self) -> Status:
        """SUCCESS once the final approach has no time left to drive."""
        return Status.SUCCESS if self.bb.get(FINAL_LEFT) == 0.0 else Status.FAILURE
