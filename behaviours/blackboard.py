"""The blackboard contract: every key the mission uses, its type, and who writes it.

Behaviours and tests take key names only from here. Values live with their producers:
Observation in perception, MotionCommand in transport, Plan in behaviours.planner.
"""

from __future__ import annotations

from dataclasses import dataclass

from behaviours.planner import Plan
from perception.observation import Observation
from transport.codec import MotionCommand


@dataclass(frozen=True)
class Key:
    name: str
    type: type | str
    writer: str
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
LANDMARKS = "/mission/landmarks"
DRIVE_GAINS = "/mission/drive_gains"
FINAL_LEFT = "/mission/final_left"
PUSH_LEFT = "/mission/push_left"

KEYS: tuple[Key, ...] = (
    Key(CLOCK, float, "runner", "simulated or wall time, s; behaviours never read a clock"),
    Key(RAW_OBSERVATION, Observation, "runner", "the newest frame's detections, as they are"),
    Key(OBSERVATION, Observation, "ConfirmBalls",
        "the balls confirmed over frames: what every decision reads"),
    Key(SURVEY_FRAMES, "list[Observation]", "Survey", "frames looked at before planning"),
    Key(SURVEY, Observation, "Survey", "the multi-frame average that Plan uses"),
    Key(PLAN, Plan, "Plan", "visiting order, rough angles, mode, predicted cost"),
    Key(COLLECTED, int, "TrackBlue", "planned stages whose ball was taken in"),
    Key(SKIPPED, int, "SearchBlue, Unstick",
        "stages given up after a full search or after being stuck too often"),
    Key(TAKEN, "tuple[int, ...]", "TrackBlue",
        "the plan's targets taken in so far (by where the mouth was), whatever the stage"),
    Key(HEADING_CORRECTION, float, "AvoidRed, SearchBlue",
        "turn (rad) made off-plan, to add to the next rough angle"),
    Key(TURN_DONE, "dict[str, float]", "RotateRoughAngle",
        "seconds of each rough turn already made, so a paused turn resumes"),
    Key(PUSHING, bool, "TrackBlue", "true during the forced push: no dodging then"),
    Key(COMMAND, "MotionCommand | None", "the running behaviour",
        "what to send this tick; None means STOP"),
    Key(SENT, MotionCommand, "runner", "the command sent last tick, for dead reckoning"),
    Key(WANTED, MotionCommand, "runner",
        "what the tree commanded last tick, before the command filters changed it"),
    Key(LINK_HEALTHY, bool, "runner", "the myRIO link's last send got through"),
    Key(RED_MEMORY, "tuple[tuple[float, float], ...]", "RememberRed",
        "red balls (robot frame, m) seen, and kept by the pose in the camera's blind zone "
        "(one seen in few frames only for a second)"),
    Key(POSE, "tuple[float, float, float]", "Localise",
        "world pose (x, y, yaw): dead reckoning between sightings, corrected by landmarks"),
    Key(LANDMARKS, "tuple[tuple[str, float, float], ...]", "Localise",
        "balls that stand still at known world places: the survey's (red ones refined by"
        " later fixes) and the green ones"),
    Key(PUSH_LEFT, "float | None", "TrackBlue",
        "seconds of the forced push still to drive (None: not pushing)"),
    Key(FINAL_LEFT, "float | None", "AlignToGoal",
        "seconds of the final approach to the basket still to drive (None: not begun)"),
    Key(DRIVE_GAINS, "tuple[float, float, float]", "Localise",
        "how the drive really moves against its calibration (forward, lateral, turn), learned"
        " from landmark fixes; every dead reckoning and open-loop move uses it"),
)

INITIAL: dict[str, object] = {
    SURVEY_FRAMES: [], SURVEY: None, PLAN: None, COLLECTED: 0, SKIPPED: 0, TAKEN: (),
    HEADING_CORRECTION: 0.0, TURN_DONE: {}, PUSHING: False, COMMAND: None,
    LINK_HEALTHY: False, SENT: MotionCommand(), WANTED: MotionCommand(), RED_MEMORY: (),
    CLOCK: 0.0, POSE: None,
    OBSERVATION: None, LANDMARKS: (), DRIVE_GAINS: (1.0, 1.0, 1.0),
    FINAL_LEFT: None, PUSH_LEFT: None,
}

__all__ = ["KEYS", "INITIAL", "Key", "MotionCommand", "Observation", "Plan"]
