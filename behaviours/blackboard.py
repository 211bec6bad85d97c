"""The blackboard contract: every key the mission uses, its type, and who writes it.

Behaviours and tests take key names only from here. Values live with their producers:
Observation in perception, MotionCommand in transport, Plan in behaviours.algorithms.order.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import py_trees

from corral.behaviours.algorithms.balls import BallEstimate
from corral.behaviours.algorithms.intake import Contacts, CountedPush, PushStart
from corral.behaviours.algorithms.order import Plan
from corral.behaviours.algorithms.pickups import Held
from corral.behaviours.algorithms.routes import Route
from corral.perception.geometry import Pose2
from corral.perception.observation import Observation
from corral.transport.codec import MotionCommand

BlackboardValues = Mapping[str, Any]
"""Some keys' values, by name, as a command filter is given them (each typed in KEYS)."""

EVERY = "every mission behaviour"  # in ``readers``: each behaviour of the tree reads it


class Client(py_trees.blackboard.Client):
    """py_trees' blackboard client, with a quicker way through its checks for a plain key.

    A mission tick reads some 85 keys and writes 20. py_trees' own ``get`` and ``set``
    go through its attribute protocol and its namespace arithmetic each time (4-5 µs), a
    sixth of the tree's tick. For a plain absolute key (the only kind ``KEYS`` has) and no
    activity stream, the same checks are made straight from the client's own sets: read
    or write access, then the remapping; a key not yet on the blackboard, a dotted or
    relative name, a denied access, or a stream being recorded goes py_trees' own way,
    with its errors and activity items.
    """

    def get(self, name: str) -> Any:
        """The key's value, as ``py_trees.blackboard.Client.get``."""
        board = py_trees.blackboard.Blackboard
        if board.activity_stream is None and name[:1] == "/" and "." not in name:
            own = object.__getattribute__
            if name in own(self, "read") or name in own(self, "write") \
                    or name in own(self, "exclusive"):
                remapped = own(self, "remappings")[name]
                if remapped in board.storage:
                    return board.storage[remapped]
        return super().get(name)

    def set(self, name: str, value: Any, overwrite: bool = True) -> bool:
        """Writes the key, as ``py_trees.blackboard.Client.set``."""
        board = py_trees.blackboard.Blackboard
        if overwrite and board.activity_stream is None and name[:1] == "/" and "." not in name:
            own = object.__getattribute__
            if name in own(self, "write") or name in own(self, "exclusive"):
                board.storage[own(self, "remappings")[name]] = value
                return True
        return super().set(name, value, overwrite)


@dataclass(frozen=True)
class Key:
    """One blackboard key: its name, its value's type, who writes and reads it, and why.

    ``writers`` and ``readers`` are class names (``Runner`` for the runner, the command
    filters by theirs). ``tests/behaviours/test_blackboard.py`` derives both from the access each
    behaviour registers and fails when they differ from what is written here.
    """

    name: str
    type: type | str
    writers: tuple[str, ...]
    readers: tuple[str, ...]
    why: str


CLOCK = "/clock/now"
RAW_OBSERVATION = "/perception/raw"
OBSERVATION = "/perception/observation"
SURVEY_FRAMES = "/perception/survey_frames"
SURVEY = "/perception/survey"
PLAN = "/plan"
COLLECTED = "/mission/collected"
SKIPPED = "/mission/skipped"
TAKEN = "/mission/taken"
HEADING_CORRECTION = "/mission/heading_correction"
TURN_DONE = "/mission/turn_done"
PUSHING = "/mission/pushing"
COMMAND = "/command"
SENT = "/link/sent"
WANTED = "/command/wanted"
LINK_HEALTHY = "/link/healthy"
RED_MEMORY = "/perception/red_memory"
POSE = "/mission/pose"
POSE_COV = "/mission/pose_cov"
GAINS_SIGMA = "/mission/drive_gains_sigma"
RESPONSE_ERROR = "/mission/response_error"
WHEELS = "/mission/wheels"
POSE_FIX = "/mission/pose_fix"
RELEASING = "/mission/releasing"
LANDMARKS = "/mission/landmarks"
DRIVE_GAINS = "/mission/drive_gains"
YAW_DRIFT = "/mission/yaw_drift"
FINAL_LEFT = "/mission/final_left"
LIFTED_AT = "/mission/lifted_at"
PUSH_LEFT = "/mission/push_left"
DODGES = "/mission/dodges"
ROUTE = "/mission/route"
HELD = "/mission/held"
DELIVERED = "/mission/delivered"
MISSING = "/mission/missing"
BALLS = "/mission/balls"
CONTACTS = "/mission/contacts"
HOMEWARD = "/mission/homeward"
DRIVE_MOVES = "/calibration/moves"
DRIVE_POSES = "/calibration/poses"
INTAKE_PUSHES = "/calibration/pushes"
INTAKE_TRAVEL = "/calibration/travel"
INTAKE_ORIGIN = "/calibration/push_origin"

KEYS: tuple[Key, ...] = (
    Key(CLOCK, float, ("Runner",), (EVERY,),
        "simulated or wall time, s; behaviours never read a clock"),
    Key(RAW_OBSERVATION, Observation, ("Runner",), ("ConfirmBalls", "MeasurePose", "SeeGreens"),
        "the newest frame's detections, as they are"),
    Key(OBSERVATION, Observation, ("ConfirmBalls",), (EVERY, "KeepOffWalls"),
        "the balls confirmed over frames: what every decision reads"),
    Key(SURVEY_FRAMES, "list[Observation]", ("Survey",), ("Survey",),
        "frames looked at before planning"),
    Key(SURVEY, Observation, ("Survey",), ("Localise", "ModelBalls", "Plan"),
        "the multi-frame average that Plan uses"),
    Key(PLAN, Plan, ("Plan",),
        ("BackOff", "BallDone", "FollowRoute", "Localise", "ModelBalls", "Plan", "ProgressGuard",
         "RotateRoughAngle", "SearchBlue", "SearchGoal", "TrackBlue", "WatchPickups"),
        "visiting order, rough angles, mode, predicted cost"),
    Key(COLLECTED, int, ("TrackBlue",), ("BallDone", "TrackBlue", "WatchPickups"),
        "planned stages whose ball was taken in"),
    Key(SKIPPED, int, ("SearchBlue", "Unstick"), ("BallDone", "SearchBlue", "TrackBlue", "Unstick",
                                                "WatchPickups"),
        "stages given up after a full search or after being stuck too often"),
    Key(TAKEN, "tuple[int, ...]", ("TrackBlue",),
        ("BackOff", "FollowRoute", "Localise", "ModelBalls", "ProgressGuard", "RotateRoughAngle",
         "SearchBlue", "SearchGoal", "TrackBlue", "WatchPickups"),
        "the plan's targets taken in so far (by where the mouth was), whatever the stage"),
    Key(HEADING_CORRECTION, float, ("RotateRoughAngle", "SearchBlue", "SearchGoal", "TurnBack"),
        ("RotateRoughAngle", "SearchBlue", "SearchGoal", "TurnBack"),
        "turn (rad) made off-plan, to add to the next rough angle"),
    Key(TURN_DONE, "dict[str, tuple[float, float]]", ("RotateRoughAngle",), ("RotateRoughAngle",),
        "each rough turn's (target heading rad, seconds still allowed), by behaviour name,"
        " so a paused turn resumes"),
    Key(PUSHING, bool, ("TrackBlue",), ("BlueInView", "FixPose", "FollowRoute", "RedInPath"),
        "true during the forced push: no dodging then"),
    Key(COMMAND, "MotionCommand | None",
        ("AlignToGoal", "BackOff", "BackOut", "CheckPickup", "CheckRelease", "ConfirmIn",
         "Detour", "DriveAlong", "FixPose", "FollowRoute", "LaneDodge", "LetOut", "LineUp",
         "LookForRefused", "ProgressGuard", "PushAt", "Release", "ReturnToStart",
         "RotateRoughAngle", "Runner", "SearchBlue", "SearchFromVantage", "SearchGoal",
         "SeeGreens", "Stop", "Survey", "TimedMove", "TrackBlue", "TurnBack", "Unstick"),
        ("Runner",),
        "what to send this tick; None means STOP (the runner clears it each tick)"),
    Key(SENT, MotionCommand, ("Runner",),
        ("AlignToGoal", "ConfirmBalls", "DeadReckon", "Localise", "ModelBalls", "RedInPath",
         "Release", "SlowNearRed", "TrackBlue"),
        "the command sent last tick, for dead reckoning"),
    Key(WANTED, MotionCommand, ("Runner",), ("Unstick",),
        "what the tree commanded last tick, before the command filters changed it"),
    Key(LINK_HEALTHY, bool, ("Runner",), ("SafeToMove",),
        "the myRIO link's last send got through"),
    Key(RED_MEMORY, "tuple[tuple[float, float], ...]", ("ModelBalls",),
        ("BackOut", "Detour", "FixPose", "FollowRoute", "KeepOffRed", "LaneDodge",
         "ProgressGuard", "RedInPath", "RotateRoughAngle", "SearchFromVantage", "SearchGoal",
         "SideOpen", "SlowNearRed", "TurnBack", "Unstick"),
        "the ball model's red balls near the body (robot frame, m): seen, and kept by the"
        " pose in the camera's blind zone (one seen in few frames only for a second)"),
    Key(POSE, "Pose2 | None", ("Localise",),
        ("AlignToGoal", "BackOff", "CheckPickup", "CheckRelease", "Detour", "FixPose",
         "FollowRoute", "KeepOffWalls", "LaneDodge", "Localise", "ModelBalls", "ProgressGuard",
         "Release", "RotateRoughAngle", "SearchBlue", "SearchFromVantage", "SearchGoal",
         "SideOpen", "TrackBlue", "Unstick", "WatchPickups"),
        "world pose (x, y, yaw): dead reckoning between sightings, corrected by landmarks"),
    Key(POSE_COV, "tuple[tuple[float, ...], ...]", ("Localise",),
        ("FixPose", "FollowRoute", "KeepOffWalls", "ModelBalls"),
        "the pose's 3×3 covariance (x, y, yaw: m², m·rad, rad²), the pose filter's"),
    Key(LANDMARKS, "tuple[tuple[str, float, float], ...]", ("Localise",),
        ("FollowRoute", "Localise", "ModelBalls", "ProgressGuard", "SearchFromVantage",
         "SearchGoal"),
        "balls that stand still at known world places: the survey's (red ones refined by"
        " later fixes) and the green ones"),
    Key(PUSH_LEFT, "float | None", ("TrackBlue",), ("TrackBlue",),
        "seconds of the forced push still to drive (None: not pushing)"),
    Key(FINAL_LEFT, "float | None", ("AlignToGoal", "CheckRelease"),
        ("AlignToGoal", "AtBasket", "Unstick"),
        "seconds of the final approach to the basket still to drive (None: not begun)"),
    Key(LIFTED_AT, "float | None", ("AlignToGoal", "Release"), ("AlignToGoal", "Release"),
        "when the lift last went up and has stayed up since, mission clock s (None: down); "
        "what the final approach lifted, the release need not lift again"),
    Key(DRIVE_GAINS, "tuple[float, float, float]", ("Localise",),
        ("AlignToGoal", "ModelBalls", "RotateRoughAngle", "SlowNearRed", "TrackBlue"),
        "how the drive really moves against its calibration (forward, lateral, turn), learned"
        " from landmark fixes; every dead reckoning and open-loop move uses it"),
    Key(GAINS_SIGMA, "tuple[float, float, float]", ("Localise",), ("TrackBlue",),
        "how unsure the pose filter is of each drive gain (forward, lateral, turn), σ: the"
        " push's account of a ball out of view holds to it"),
    Key(RESPONSE_ERROR, float, ("Localise",),
        ("AlignToGoal", "KeepOffRed", "KeepOffWalls", "RotateRoughAngle", "SlowNearRed",
         "TrackBlue"),
        "how much slower than calibrated the wheels respond, s: the pose filter learns it;"
        " every brake and coast reads the drive's response and run-on through it"
        " (DriveCalibration.response_s, run_on_s)"),
    Key(POSE_FIX, "tuple[Pose2, Pose2] | None", ("Localise",), ("ModelBalls",),
        "this tick's landmark fix: the pose the commands predicted and the pose it was"
        " corrected to (None: no fix this tick); what was placed by the one moves with it"),
    Key(WHEELS, "Odometry", ("Localise",), ("RotateRoughAngle",),
        "the wheels as every command sent has set them (Localise's odometry: the commands"
        " still on their way, the speed they are at): a coast that begins mid-motion starts"
        " from what is in flight, not from rest"),
    Key(RELEASING, bool, ("Release",), ("KeepOffWalls",),
        "True while Release runs: the wall filter lets the body in to the basket wall as far"
        " as Release pushes in (its front_within_m), whatever the pose's σ"),
    Key(YAW_DRIFT, float, ("Localise",), (),
        "the yaw drift while moving that Localise learned, rad/s: no decision reads it; the"
        " logs carry it for corral fit-world"),
    Key(DODGES, "dict[str, DodgeMemory]", ("BackOut", "Detour", "LaneDodge"),
        ("BackOut", "Detour", "DetourAllowed", "LaneDodge", "SideOpen"),
        "per stage, what the last dodge left for the next: the side that did not clear, the"
        " side that did and when, whether it backed out"),
    Key(ROUTE, Route, ("FollowRoute", "ProgressGuard"),
        ("FollowRoute", "ProgressGuard", "SlowNearRed"),
        "the leg being driven: its waypoints still ahead (world frame), its target, how often"
        " it was planned, and where the progress guard saw it stall"),
    Key(HELD, "tuple[Held, ...]", ("CheckPickup", "Release", "TrackBlue", "WatchPickups"),
        ("AllHeld", "CheckPickup", "ModelBalls", "Release", "TrackBlue", "WatchPickups"),
        "each ball believed held: where (world frame, m) and when it was taken in, and"
        " whether the camera saw it go in; one seen on the floor there soon after is not"),
    Key(DELIVERED, int, ("CheckRelease", "Release"),
        ("AllHeld", "CheckRelease", "ModelBalls", "Release", "WatchPickups"),
        "blue balls believed let go into the basket: a release counts what it held, and a"
        " ball seen spilled back in front of the basket is taken off again"),
    Key(MISSING, "tuple[tuple[float, float], ...]", ("WatchPickups",),
        ("FollowRoute", "ProgressGuard", "WatchPickups"),
        "blue balls on the floor that must still be fetched (a missed pick-up), where last"
        " seen (world frame, m)"),
    Key(BALLS, "tuple[BallEstimate, ...]", ("ModelBalls",),
        ("BackOff", "FollowRoute", "ProgressGuard", "RotateRoughAngle", "SearchBlue",
         "SearchFromVantage", "SearchGoal", "TrackBlue", "WatchPickups"),
        "every ball the model holds (behaviours/algorithms/balls.py): where (world frame, m),"
        " how it rolls, how sure (its 2×2 covariance, the pose's share in), resting, rolling"
        " or taken in, whether the body moved it, and which planned ball it is"),
    Key(CONTACTS, "Contacts | None", ("ModelBalls",), ("TrackBlue",),
        "what the robot learned of its contacts (behaviours/algorithms/intake.py): how"
        " reliably the roller takes a ball in, by the speed it meets it (from the pushes the"
        " camera refuted or did not, and the looks), and the floor's roll time; None before"
        " the first tick"),
    Key(HOMEWARD, bool, ("CheckRelease", "Homeward"), ("AllHeld", "WatchPickups"),
        "the fetch is over and the robot heads home: what it holds is decided (a halt that"
        " restarts the run does not send it fetching again, nor does a ball seen later)"),
    Key(DRIVE_MOVES, "list[Move]", ("TimedMove",), ("MoveDone", "MovesBegun", "ReturnToStart",
                                                      "TimedMove", "WiredAsConfigured"),
        "corral calibrate-drive: the scripted moves made so far, with their times"),
    Key(DRIVE_POSES, "list[tuple[float, Pose2]]", ("MeasurePose",),
        ("MeasurePose", "ReturnToStart", "WiredAsConfigured"),
        "corral calibrate-drive: each frame's capture time and the pose its green balls give"),
    Key(INTAKE_PUSHES, "list[CountedPush]", ("ConfirmIn", "LookForRefused"),
        ("ConfirmIn", "Counted", "LookForRefused", "Refused"),
        "corral calibrate-intake: each push made so far, its meeting speed and what the camera"
        " saw of its ball (in, refused, or unclear)"),
    Key(INTAKE_TRAVEL, "Pose2", ("DeadReckon",),
        ("ConfirmIn", "DriveAlong", "DeadReckon", "LookForRefused", "PushAt"),
        "corral calibrate-intake: where the commands sent moved the body since the"
        " calibration began, as calibrated (that start's frame, m and rad)"),
    Key(INTAKE_ORIGIN, "PushStart | None", ("PushAt",),
        ("ConfirmIn", "DriveAlong", "LookForRefused", "PushAt"),
        "corral calibrate-intake: when and where the push under way began (INTAKE_TRAVEL's"
        " frame), and the other blue things in view then; the drives back and to let the"
        " ball out are measured from it"),
)

INITIAL: dict[str, object] = {
    SURVEY_FRAMES: [], SURVEY: None, PLAN: None, COLLECTED: 0, SKIPPED: 0, TAKEN: (),
    HEADING_CORRECTION: 0.0, TURN_DONE: {}, PUSHING: False, COMMAND: None,
    LINK_HEALTHY: False, SENT: MotionCommand(), WANTED: MotionCommand(), RED_MEMORY: (),
    CLOCK: 0.0, POSE: None, POSE_COV: None, GAINS_SIGMA: None, RESPONSE_ERROR: 0.0,
    WHEELS: None, POSE_FIX: None, RELEASING: False,
    OBSERVATION: None, LANDMARKS: (), DRIVE_GAINS: (1.0, 1.0, 1.0), YAW_DRIFT: 0.0,
    FINAL_LEFT: None, LIFTED_AT: None, PUSH_LEFT: None, DODGES: {}, ROUTE: Route(""),
    HELD: (), DELIVERED: 0, MISSING: (), BALLS: (), CONTACTS: None, HOMEWARD: False,
    DRIVE_MOVES: [], DRIVE_POSES: [], INTAKE_PUSHES: [], INTAKE_TRAVEL: Pose2(0.0, 0.0, 0.0),
    INTAKE_ORIGIN: None,
}

__all__ = ["EVERY", "KEYS", "INITIAL", "BallEstimate", "Held", "Contacts", "CountedPush", "Key",
           "PushStart", "MotionCommand", "Observation", "Plan", "Route"]
