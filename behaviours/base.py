"""What every mission behaviour shares: its blackboard client, the clock, the command.

What every mission behaviour shares: its blackboard client, the clock, the current
Observation, and writing the one command of the tick.
"""

from __future__ import annotations

import math
from collections import deque
from typing import ClassVar

import py_trees
from py_trees.common import Access

from corral.behaviours.blackboard import CLOCK, COMMAND, OBSERVATION
from corral.behaviours.settings import DriveCalibration
from corral.perception.observation import Observation
from corral.transport.codec import MotionCommand

STAGES = ("survey", "rough turns", "approach", "push", "dodge", "home", "squaring up",
          "release", "search", "stopped")
"""The mission's stages, in the order ``corral bench`` shows where its seconds went."""


def clamp(v: float, limit: float) -> float:
    """``v`` limited to [-limit, limit]."""
    return max(-limit, min(limit, v))


class Odometry:
    """What the commands sent moved the body since the previous call, as calibrated.

    The one dead-reckoning step of every behaviour that keeps things in the robot's frame. A
    command reaches the wheels ``latency_s`` after it is sent, less the dead band, and the
    wheels follow it with a first-order lag (``response_time_s``), so the body is taken to
    move at the lagging speed, not the one asked for: a turn is still going on for a while
    after its command stopped, and a sighting during it must not be read against a heading the
    body has not reached yet.
    """

    def __init__(self, drive: DriveCalibration, now: float | None = None,
                 cmd: MotionCommand | None = None) -> None:
        """Started at ``now`` with the wheels at ``cmd``'s speed, or unstarted, at rest."""
        self.cal = drive
        self.last = now
        self.speed = (0.0, 0.0, 0.0) if cmd is None else (cmd.forward, cmd.left, cmd.turn)
        self.sent: deque[tuple[float, tuple[float, float, float]]] = deque()
        self.acting = self.speed  # the command the wheels act on now
        self.dspeed = (0.0, 0.0, 0.0)  # d speed / d response time (command units per s)
        self.per_lag = (0.0, 0.0, 0.0)  # d (the last step's motion) / d response time

    @staticmethod
    def moving(cmd: MotionCommand) -> bool:
        """True when ``cmd`` asks for motion."""
        return bool(cmd.forward or cmd.left or cmd.turn)

    def __call__(self, now: float, cmd: MotionCommand,
                 gains: tuple[float, float, float] = (1.0, 1.0, 1.0),
                 response_s: float | None = None) -> tuple[float, float, float]:
        """The body's motion (forward m, left m, turn rad) since the last call, at ``gains``.

        ``response_s``: the wheels' response time (None: the calibrated one). ``per_lag``
        then holds how this motion changes per second more of it (the pose filter learns
        the response from that).
        """
        dt = 0.0 if self.last is None else now - self.last
        self.last = now
        cal = self.cal
        self.sent.append((now, (cmd.forward, cmd.left, cmd.turn)))
        while self.sent and self.sent[0][0] <= now - cal.latency_s + 1e-9:
            self.acting = tuple(0.0 if abs(v) < cal.dead_band else v  # type: ignore[assignment]
                                for v in self.sent.popleft()[1])
        tau = cal.response_time_s if response_s is None else response_s
        decay = 0.0 if tau <= 0.0 else math.exp(-dt / tau)
        k, dk = 1.0 - decay, (0.0 if tau <= 0.0 else -decay * dt / (tau * tau))
        self.dspeed = tuple(w * (1.0 - k) + (c - v) * dk for w, v, c in  # type: ignore[assignment]
                            zip(self.dspeed, self.speed, self.acting, strict=True))
        self.speed = tuple(v + k * (c - v) for v, c in  # type: ignore[assignment]
                           zip(self.speed, self.acting, strict=True))
        self.per_lag = cal.motion(*self.dspeed, dt, gains)
        return cal.motion(*self.speed, dt, gains)

    def coast(self, gains: tuple[float, float, float] = (1.0, 1.0, 1.0),
              response_s: float | None = None, dt: float = 1 / 30) -> tuple[float, float, float]:
        """How far the body still moves (forward m, left m, turn rad) if STOP is sent from now.

        The commands already on their way reach the wheels first, then the wheels slow down
        with their response: where a lagging robot must stop commanding to end on its mark.
        """
        ghost = Odometry(self.cal, self.last or 0.0)
        ghost.speed, ghost.acting, ghost.sent = self.speed, self.acting, deque(self.sent)
        tau = self.cal.response_time_s if response_s is None else response_s
        total = [0.0, 0.0, 0.0]
        t = ghost.last or 0.0
        for _ in range(int((self.cal.latency_s + 5 * tau) / dt) + 1):
            t += dt
            step = ghost(t, MotionCommand(), gains, response_s)
            total = [a + b for a, b in zip(total, step, strict=True)]
        return (total[0], total[1], total[2])


class MissionBehaviour(py_trees.behaviour.Behaviour):
    """A behaviour of the mission: reads the clock and the Observation.

    Subclasses name the other keys they read and write in ``reads`` and ``writes``; the
    blackboard client registers exactly those. An action (``commands`` true) may also
    write ``/command``; conditions and the data-gathering branch may not.
    """

    reads: tuple[str, ...] = ()
    writes: tuple[str, ...] = ()
    commands: ClassVar[bool] = True
    stage = "other"  # the stage (one of STAGES) whose time a tick running this counts to

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.bb = self.attach_blackboard_client(name=name)
        for key in (CLOCK, OBSERVATION, *self.reads):
            self.bb.register_key(key=key, access=Access.READ)
        for key in ((COMMAND,) if self.commands else ()) + tuple(self.writes):
            self.bb.register_key(key=key, access=Access.WRITE)

    @property
    def now(self) -> float:
        """The mission's clock, s (simulated or wall time: the runner's)."""
        return float(self.bb.get(CLOCK))

    @property
    def obs(self) -> Observation:
        """The confirmed Observation of this tick."""
        return self.bb.get(OBSERVATION)

    def drive(self, forward: float = 0.0, left: float = 0.0, turn: float = 0.0,
              roller: float = 0.0, lift: float = 0.0) -> None:
        """Writes this tick's command (all zero: STOP); only actions may."""
        self.bb.set(COMMAND, MotionCommand(forward, left, turn, roller, lift))


class Condition(MissionBehaviour):
    """A condition: SUCCESS or FAILURE within one tick, no state kept, no command."""

    commands = False
