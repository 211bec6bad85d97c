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
    wheels follow it with a first-order response (``response_time_s``), so the body is taken
    to move at the responding speed, not the one asked for: a turn is still going on for a
    while after its command stopped, and a sighting during it must not be read against a
    heading the body has not reached yet. Each step's travel is the response integrated
    over the step (not its end speed times the step), so it also says, at any response
    time including 0, how the travel changes with the response: the pose filter learns the
    response error from that.
    """

    def __init__(self, drive: DriveCalibration, now: float | None = None,
                 cmd: MotionCommand | None = None,
                 speed: tuple[float, float, float] | None = None) -> None:
        """Started at ``now`` with the wheels at ``speed`` (default: ``cmd``'s), or at rest.

        ``cmd``: the command the wheels act on at the start (default: none, at rest).
        """
        self.cal = drive
        self.last = now
        self.acting = (0.0, 0.0, 0.0) if cmd is None else (cmd.forward, cmd.left, cmd.turn)
        self.speed = self.acting if speed is None else speed  # command units, the wheels'
        self.sent: deque[tuple[float, tuple[float, float, float]]] = deque()
        self.dspeed = (0.0, 0.0, 0.0)  # d speed / d response time (command units per s)
        self.per_response = (0.0, 0.0, 0.0)  # d (the last step's travel) / d response time

    @property
    def acting_moves(self) -> bool:
        """True when the command the wheels act on now (late, less the dead band) moves them."""
        return any(self.acting)

    def __call__(self, now: float, cmd: MotionCommand,
                 gains: tuple[float, float, float] = (1.0, 1.0, 1.0),
                 response_s: float | None = None) -> tuple[float, float, float]:
        """The body's motion (forward m, left m, turn rad) since the last call, at ``gains``.

        ``cmd`` is the command sent at the last call (the runner's ``/command/sent``): the
        one on the wire since then. It reaches the wheels ``latency_s`` after it was sent,
        as the commands before it did. ``response_s``: the wheels' response time (None: the
        calibrated one); ``per_response`` then holds how this motion changes per second
        more of it.
        """
        sent_at = now if self.last is None else self.last
        dt = now - sent_at
        self.last = now
        cal = self.cal
        self.sent.append((sent_at, (cmd.forward, cmd.left, cmd.turn)))
        while self.sent and self.sent[0][0] <= sent_at - cal.latency_s + 1e-9:
            forward, left, turn = (0.0 if abs(v) < cal.dead_band else v
                                   for v in self.sent.popleft()[1])
            self.acting = (forward, left, turn)
        tau = cal.response_time_s if response_s is None else max(0.0, response_s)
        mean, dmean, self.speed, self.dspeed = respond(self.speed, self.dspeed, self.acting,
                                                       tau, dt)
        self.per_response = cal.motion(*dmean, dt, gains)
        return cal.motion(*mean, dt, gains)

    def coast(self, gains: tuple[float, float, float] = (1.0, 1.0, 1.0),
              response_s: float | None = None, dt: float = 1 / 30) -> tuple[float, float, float]:
        """Where the body comes to rest if it is told to stop now: (forward m, left m, turn rad).

        In the body's frame now.

        The same account as ``DriveCalibration.run_on_s``: the command on the wire goes on for
        the loop's own delay (what the body is seen to be doing now, it did that long ago),
        the commands already on their way reach the wheels, then the wheels slow down with
        their response: where a responding robot must stop commanding to end on its mark.
        """
        ghost = Odometry(self.cal, self.last or 0.0)
        ghost.speed, ghost.acting, ghost.sent = self.speed, self.acting, deque(self.sent)
        on_wire = MotionCommand(*(self.sent[-1][1] if self.sent else self.acting))
        tau = self.cal.response_time_s if response_s is None else response_s
        x = y = yaw = 0.0  # in the body's frame now: each step along the heading it is at
        t = start = ghost.last or 0.0
        steps = int((self.cal.loop_delay_s + self.cal.latency_s + 5 * tau) / dt) + 1
        for _ in range(steps):
            t += dt
            cmd = on_wire if t - start <= self.cal.loop_delay_s + 1e-9 else MotionCommand()
            df, dl, dth = ghost(t, cmd, gains, response_s)
            mid = yaw + dth / 2
            x += df * math.cos(mid) - dl * math.sin(mid)
            y += df * math.sin(mid) + dl * math.cos(mid)
            yaw += dth
        return (x, y, yaw)


Axes = tuple[float, float, float]


def respond(speed: Axes, dspeed: Axes, acting: Axes, tau: float, dt: float
            ) -> tuple[Axes, Axes, Axes, Axes]:
    """A first-order response to ``acting`` over ``dt``, integrated exactly.

    From ``speed`` (and its sensitivity ``dspeed`` to the response time ``tau``): the mean
    speed over the step, its sensitivity to ``tau``, and the speed and sensitivity at the
    step's end. Within the step the speed is c + (v - c) e^(-t/tau); at ``tau`` 0 the speed
    jumps, and the mean still depends on ``tau`` by (v - c) for a command that changed.
    """
    if dt <= 0.0:
        return speed, (0.0, 0.0, 0.0), speed, dspeed
    decay = 0.0 if tau <= 0.0 else math.exp(-dt / tau)
    share = 0.0 if tau <= 0.0 else tau * (1.0 - decay) / dt  # mean of e^(-t/tau) over dt
    dshare = 1.0 / dt if tau <= 0.0 else (1.0 - decay) / dt - decay / tau  # d share / d tau
    dend = 0.0 if tau <= 0.0 else decay * dt / (tau * tau)  # d decay / d tau
    gaps = [v - c for v, c in zip(speed, acting, strict=True)]

    def axes(values: list[float]) -> Axes:
        return values[0], values[1], values[2]
    return (axes([c + gap * share for c, gap in zip(acting, gaps, strict=True)]),
            axes([w * share + gap * dshare for w, gap in zip(dspeed, gaps, strict=True)]),
            axes([c + gap * decay for c, gap in zip(acting, gaps, strict=True)]),
            axes([w * decay + gap * dend for w, gap in zip(dspeed, gaps, strict=True)]))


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
