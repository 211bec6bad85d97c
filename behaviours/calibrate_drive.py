"""The drive calibration's behaviours: scripted moves, and the pose from the green balls.

``corral calibrate-drive`` (trees/tools/calibrate_drive.py) runs them in a tree of their own: a
check that both green balls are in view, then each TimedMove in turn, while MeasurePose
writes down every frame's pose. The fit (behaviours/algorithms/calibrate_drive.py) reads both.
"""

from __future__ import annotations

import math
import statistics

from py_trees.common import Status

from corral.behaviours.algorithms.calibrate_drive import Move, wiring_mistakes
from corral.behaviours.algorithms.fixes import basket_pairs, fit_pose
from corral.behaviours.base import Condition, MissionBehaviour, proportional
from corral.behaviours.blackboard import DRIVE_MOVES, DRIVE_POSES, RAW_OBSERVATION
from corral.behaviours.drive import DriveCalibration
from corral.behaviours.settings import ArenaSettings
from corral.perception.geometry import Pose2, wrap
from corral.perception.observation import Observation

SPACING_TOLERANCE_M = 0.05  # two green balls this near the basket's spacing are its pair, m
MAX_RANGE_M = 2.5  # the basket's green balls are nearer than this; farther ones are not them, m


def basket_pose(obs: Observation | None, arena: ArenaSettings) -> Pose2 | None:
    """The robot's world pose from the basket's two green balls in ``obs``, or None.

    Of the green blobs in range, the pair nearest the basket's spacing is taken: a green
    thing seen over the basket wall is farther, and rarely at that spacing from a ball.
    """
    if obs is None:
        return None
    near = [b.xy for b in obs.green if b.range <= MAX_RANGE_M]
    spacing = 2 * arena.green_half_spacing_m
    pairs = sorted(((abs(math.dist(a, b) - spacing), [a, b])
                    for k, a in enumerate(near) for b in near[k + 1:]), key=lambda t: t[0])
    if not pairs:
        return None
    matched = basket_pairs(pairs[0][1], arena.green_x_m, arena.green_half_spacing_m,
                           SPACING_TOLERANCE_M)
    return fit_pose(matched, 0.0, 0.0) if matched else None


def median_pose(poses: list[Pose2]) -> Pose2:
    """The component-wise median of ``poses`` (a wrong frame or two do not move it)."""
    yaw0 = poses[0].yaw
    return Pose2(statistics.median(p.x for p in poses), statistics.median(p.y for p in poses),
                 yaw0 + statistics.median(wrap(p.yaw - yaw0) for p in poses))


class SeeGreens(MissionBehaviour):
    """RUNNING, still, until a frame shows both green balls at the basket's spacing.

    SUCCESS then; FAILURE when none has for ``wait_s`` (the robot is not facing the basket).
    """

    reads = (RAW_OBSERVATION,)

    def __init__(self, arena: ArenaSettings, wait_s: float = 3.0,
                 name: str = "See both green balls") -> None:
        super().__init__(name)
        self.arena, self.wait_s, self.since = arena, wait_s, 0.0

    def initialise(self) -> None:
        """Starts the clock."""
        self.since = self.now

    def update(self) -> Status:
        """SUCCESS when :func:`basket_pose` finds the pose; FAILURE after ``wait_s``."""
        pose = basket_pose(self.bb.get(RAW_OBSERVATION), self.arena)
        if pose is not None:
            self.feedback_message = f"at ({pose.x:.2f}, {pose.y:.2f}) m from the basket"
            return Status.SUCCESS
        self.drive()
        self.feedback_message = "waiting for both green balls"
        return Status.FAILURE if self.now - self.since > self.wait_s else Status.RUNNING


class MeasurePose(MissionBehaviour):
    """Always SUCCESS; appends each new frame's pose from the green balls to the record.

    It reads the raw detections, stamped at their capture: confirming them would move
    them by the very drive calibration being measured.
    """

    commands = False
    reads = (RAW_OBSERVATION, DRIVE_POSES)
    writes = (DRIVE_POSES,)

    def __init__(self, arena: ArenaSettings, name: str = "Measure the pose") -> None:
        super().__init__(name)
        self.arena = arena
        self.last_frame: int | None = None

    def update(self) -> Status:
        """Adds the pose of a new frame, if both green balls are in it."""
        obs = self.bb.get(RAW_OBSERVATION)
        if obs is None or obs.frame == self.last_frame:
            return Status.SUCCESS
        self.last_frame = obs.frame
        pose = basket_pose(obs, self.arena)
        if pose is not None:
            self.bb.set(DRIVE_POSES, [*self.bb.get(DRIVE_POSES), (obs.stamp, pose)])
        self.feedback_message = f"{len(self.bb.get(DRIVE_POSES))} poses"
        return Status.SUCCESS


class MoveDone(Condition):
    """SUCCESS when the move named ``move`` is recorded already.

    Progress lives on the blackboard: after the guard has held the robot the moves go on
    where they stopped, and the one cut short is made again.
    """

    reads = (DRIVE_MOVES,)

    def __init__(self, move: str) -> None:
        super().__init__(f"{move}: done?")
        self.move = move

    def update(self) -> Status:
        """SUCCESS when ``/calibration/moves`` holds the move."""
        done = any(m.name == self.move for m in self.bb.get(DRIVE_MOVES))
        return Status.SUCCESS if done else Status.FAILURE


class MovesBegun(Condition):
    """SUCCESS once a move is recorded: the start is known, the green balls were seen.

    After the safety guard has held the robot, the moves go on from where they stopped,
    wherever a probe left it, without asking again for both green balls at once.
    """

    reads = (DRIVE_MOVES,)

    def __init__(self, name: str = "Moves begun?") -> None:
        super().__init__(name)

    def update(self) -> Status:
        """SUCCESS when ``/calibration/moves`` holds any move."""
        done = len(self.bb.get(DRIVE_MOVES))
        self.feedback_message = f"{done} moves done"
        return Status.SUCCESS if done else Status.FAILURE


class ReturnToStart(MissionBehaviour):
    """RUNNING while driving back to where the calibration began, by the green balls' pose.

    A drive drifts while it moves (in heading most of all); going back to the first pose
    measured, and facing as it did, before each move keeps both green balls in view and
    the robot near its start. SUCCESS within ``tolerance_m`` and ``tolerance_deg``, or
    after ``max_s``; while no fresh pose comes it holds still.
    """

    reads = (DRIVE_POSES, DRIVE_MOVES)

    START_FRAMES = 15  # the start is the median of the first this many poses (at rest)
    RECENT_FRAMES = 8  # where the robot is: the median of the last this many poses
    MAX_AWAY_M = 0.8  # farther than this from the start is a wrong pose, not a drift: FAILURE

    def __init__(self, name: str, drive: DriveCalibration, gain: float = 1.5,
                 max_command: float = 0.3, min_command: float = 0.08,
                 tolerance_m: float = 0.015, tolerance_deg: float = 1.5,
                 max_s: float = 6.0, trusted_after_s: float | None = None) -> None:
        super().__init__(name)
        # While the probes run (``trusted_after_s``: their rest time), only an axis whose
        # probes went the commanded way is driven: a reversed one would run away.
        self.trusted_after_s = trusted_after_s
        self.cal, self.gain = drive, gain
        self.max_command, self.min_command = max_command, min_command
        self.tolerance_m, self.tolerance = tolerance_m, math.radians(tolerance_deg)
        self.max_s, self.since = max_s, 0.0

    def initialise(self) -> None:
        """Starts the clock."""
        self.since = self.now

    def command(self, error: float, full: float, tolerance: float) -> float:
        """A proportional command toward ``error`` (in units of ``full`` per second)."""
        if abs(error) <= tolerance:
            return 0.0
        return proportional(error, full, self.gain, self.max_command, self.min_command)

    def update(self) -> Status:
        """Drives toward the first pose until within the tolerances."""
        poses = self.bb.get(DRIVE_POSES)
        late = self.now - self.since > self.max_s
        if len(poses) < self.START_FRAMES or self.now - poses[-1][0] > 0.25:
            self.drive()
            self.feedback_message = "waiting for poses"
            return Status.SUCCESS if late else Status.RUNNING
        start = median_pose([p for _, p in poses[:self.START_FRAMES]])
        here = median_pose([p for _, p in poses[-self.RECENT_FRAMES:]])
        ex, ey = here.relative(start.xy)
        eyaw = wrap(start.yaw - here.yaw)
        if math.hypot(ex, ey) > self.MAX_AWAY_M:
            self.feedback_message = f"{math.hypot(ex, ey):.2f} m from the start: a wrong pose"
            return Status.FAILURE
        cal, trusted = self.cal, self.trusted()
        forward = self.command(ex, cal.forward_full_mps, self.tolerance_m) * trusted["forward"]
        left = self.command(ey, cal.lateral_full_mps, self.tolerance_m) * trusted["left"]
        turn = self.command(eyaw, math.radians(cal.turn_full_deg_s),
                            self.tolerance) * trusted["turn"]
        if late or forward == left == turn == 0.0:
            self.feedback_message = f"at the start ({ex:+.3f}, {ey:+.3f} m)"
            return Status.SUCCESS
        self.drive(forward=forward, left=left, turn=turn)
        self.feedback_message = f"back to the start: {ex:+.2f}, {ey:+.2f} m, " \
            f"{math.degrees(eyaw):+.1f}°"
        return Status.RUNNING


    def trusted(self) -> dict[str, float]:
        """1.0 for each axis this may drive; while probing, 0.0 for an axis not yet shown right."""
        if self.trusted_after_s is None:
            return dict.fromkeys(("forward", "left", "turn"), 1.0)
        moves = [m for m in self.bb.get(DRIVE_MOVES) if m.probe]
        wrong = {m.axis for m in wiring_mistakes(moves, list(self.bb.get(DRIVE_POSES)),
                                                 self.trusted_after_s, self.cal.full_speeds())}
        probed = {m.axis for m in moves}
        return {axis: float(axis in probed and axis not in wrong)
                for axis in ("forward", "left", "turn")}


class TimedMove(MissionBehaviour):
    """RUNNING while holding one command for ``hold_s``, then STOP for ``settle_s``; SUCCESS.

    On success the move (when the command began and stopped, when the wheels were still
    again) is appended to ``/calibration/moves``; holding still (command 0) is not.
    """

    reads = (DRIVE_MOVES,)
    writes = (DRIVE_MOVES,)

    def __init__(self, name: str, axis: str, command: float, hold_s: float,
                 settle_s: float, kind: str = "move") -> None:
        super().__init__(name)
        self.axis, self.command, self.hold_s, self.settle_s = axis, command, hold_s, settle_s
        self.kind = kind  # a ramp rises from 0 to ``command`` over the hold
        self.began = self.stopped = 0.0

    def initialise(self) -> None:
        """Starts the move's clock."""
        self.began, self.stopped = self.now, 0.0

    def update(self) -> Status:
        """Holds the command, then STOP, then records the move."""
        elapsed = self.now - self.began
        if elapsed < self.hold_s:
            share = elapsed / self.hold_s if self.kind == "ramp" else 1.0
            self.drive(**{self.axis: self.command * share})
            self.feedback_message = f"{self.name}: {self.command:+.2f} {self.axis}"
            return Status.RUNNING
        if not self.stopped:
            self.stopped = self.now  # the first tick that sends STOP
        if self.now - self.stopped < self.settle_s:
            self.drive()
            self.feedback_message = f"{self.name}: settling"
            return Status.RUNNING
        if self.command:  # holding still is no move to measure
            move = Move(self.name, self.axis, self.command, self.began, self.stopped, self.now,
                        kind=self.kind)
            self.bb.set(DRIVE_MOVES, [*self.bb.get(DRIVE_MOVES), move])
        self.feedback_message = f"{self.name}: done"
        return Status.SUCCESS


class WiredAsConfigured(Condition):
    """SUCCESS when every probe moved the way it was commanded; FAILURE names what did not.

    A reversed sign or two swapped indices in ``myrio.frame`` make a move go the other way
    or along another axis (:func:`wiring_mistakes`). Nothing is fitted then: the probes come
    in pairs that cancel, so the robot is back near its start, and the tree stops there.
    """

    reads = (DRIVE_MOVES, DRIVE_POSES)

    def __init__(self, drive: DriveCalibration, rest_s: float,
                 name: str = "Wired as configured?") -> None:
        super().__init__(name)
        self.full = drive.full_speeds()
        self.rest_s = rest_s

    def update(self) -> Status:
        """FAILURE when :func:`wiring_mistakes` finds any axis that moved wrong."""
        mistakes = wiring_mistakes([m for m in self.bb.get(DRIVE_MOVES) if m.probe],
                                   list(self.bb.get(DRIVE_POSES)), self.rest_s, self.full)
        if mistakes:
            self.feedback_message = "; ".join(f"{m.axis} moved along {m.moved} ({m.sign:+d})"
                                              for m in mistakes)
            return Status.FAILURE
        self.feedback_message = "every axis moved the way it was commanded"
        return Status.SUCCESS
