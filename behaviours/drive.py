"""The drive's model: its calibration, and where the commands sent move the body.

``DriveCalibration`` (config key ``behaviours.drive``) holds the full-scale speeds, the
wheels' latency and response with how well they are known, and the one account of how long
the body runs on after a change of command (``run_on_s``, ``brake_m``). ``Odometry`` is the
one dead-reckoning step: the commands on the wire through the latency and the first-order
response (``respond``) to the body's motion. Measured on the robot by ``corral
calibrate-drive``; the pose filter learns the gains and the response error from sightings.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

from corral.transport.codec import MotionCommand


@dataclass(frozen=True)
class DriveCalibration:
    """Config key ``behaviours.drive``: full-scale speeds, the wheels' response and latency.

    With how well they are known (``gain_sigma``, ``response_sigma_s``: the pose filter's
    priors), and the one account of how long the body runs on after a change of command.
    Words: the *latency* is the dead time before the wheels act on a command; the
    *response* is the wheels' first-order time constant, as calibrated plus the *response
    error* the pose filter learns; the *run-on* is latency, response and the loop's own
    delay together: how long the body goes on at its speed after STOP is sent.
    """
    forward_full_mps: float = field(metadata={"range": (0.01, 5.0)})
    lateral_full_mps: float = field(metadata={"range": (0.01, 5.0)})
    turn_full_deg_s: float = field(metadata={"range": (1.0, 720.0)})
    response_time_s: float = field(metadata={"range": (0.0, 2.0)})
    latency_s: float = field(metadata={"range": (0.0, 1.0)})
    dead_band: float = field(metadata={"range": (0.0, 0.5)})
    gain_sigma: float = field(metadata={"range": (0.0, 1.0)})
    response_sigma_s: float = field(metadata={"range": (0.0, 1.0)})
    loop_delay_s: float = field(metadata={"range": (0.0, 1.0)})

    def response_s(self, error: float | None = 0.0) -> float:
        """The wheels' response in effect: as calibrated plus the learned error, at least 0, s.

        ``error``: ``/mission/response_error`` (None: not learned yet, 0).
        """
        return max(0.0, self.response_time_s + float(error or 0.0))

    def run_on_s(self, error: float | None = 0.0) -> float:
        """How long the body runs on at its speed after STOP is sent, s.

        The loop's own delay, the latency, then the response in effect (``response_s``):
        what a motion taken out now still travels for. Every brake uses this one account.
        """
        return self.loop_delay_s + self.latency_s + self.response_s(error)

    def brake_m(self, from_mps: float, to_mps: float, error: float | None = 0.0,
                within: float = 0.1) -> float:
        """How far the body goes while a drop of its command to a lower speed takes hold, m.

        From the command's drop until the speed is within ``within`` of the drop from the
        new speed. The same account as ``run_on_s``: the loop's delay and the latency at the old
        speed, then the response's first-order fall (its time constant in effect).
        """
        dead, tau = self.loop_delay_s + self.latency_s, self.response_s(error)
        drop = max(0.0, from_mps - to_mps)
        fall_s = tau * math.log(1.0 / within) if drop > 0 else 0.0
        return dead * from_mps + to_mps * fall_s + drop * tau * (1.0 - within)

    def full_speeds(self) -> dict[str, float]:
        """Each axis's speed at full scale, SI: forward and left m/s, turn rad/s."""
        return {"forward": self.forward_full_mps, "left": self.lateral_full_mps,
                "turn": math.radians(self.turn_full_deg_s)}

    def turn_rate(self, speed: float) -> float:
        """rad/s at a turn command of ``speed``."""
        return abs(speed) * math.radians(self.turn_full_deg_s)

    def motion(self, forward: float, left: float, turn: float, dt: float,
               gains: tuple[float, float, float] = (1.0, 1.0, 1.0)
               ) -> tuple[float, float, float]:
        """What a command held for ``dt`` moves the body: (forward m, left m, turn rad).

        What a command held for ``dt`` moves the body, as calibrated and corrected by the
        learned ``gains`` (forward, lateral, turn): (forward m, left m, turn rad), the
        translation along the body's axes.
        """
        return (forward * self.forward_full_mps * dt * gains[0],
                left * self.lateral_full_mps * dt * gains[1],
                turn * math.radians(self.turn_full_deg_s) * dt * gains[2])

    def toward(self, dx: float, dy: float, largest: float) -> tuple[float, float]:
        """The (forward, left) command that moves the body along (dx, dy).

        As calibrated, with its larger part ``largest``; none for no motion.
        """
        f, left = dx / self.forward_full_mps, dy / self.lateral_full_mps
        if f == left == 0.0:
            return 0.0, 0.0  # already there
        scale = largest / max(abs(f), abs(left))
        return f * scale, left * scale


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
