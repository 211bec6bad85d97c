"""Arena physics: a holonomic robot, a roller mouth, pushed balls, walls, the basket.

Arena physics: a holonomic robot with a first-order drive, a roller mouth that takes in
balls, balls pushed by the body, walls that stop it, and release into the basket.

Lock-step: :meth:`World.step` advances simulated time by exactly ``dt`` for one command,
so the same scenario, seed and settings give the same run to the bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from corral.perception.geometry import Pose2
from corral.sim.config import SimSettings
from corral.sim.faults import Faults
from corral.sim.scenario import BALL_RADIUS_M, Scenario
from corral.transport.codec import STOP, MotionCommand


@dataclass
class SimBall:
    """A ball in the world: position, velocity and state (on the floor, in, released)."""
    color: str
    x: float
    y: float
    state: str = "floor"  # floor, carried or delivered
    touched: bool = False
    vx: float = 0.0  # rolling after a push, m/s (world frame)
    vy: float = 0.0


@dataclass(frozen=True)
class Event:
    """Something that happened: pickup, touch, wall, release or drop (world frame)."""

    t: float
    kind: str
    x: float
    y: float
    color: str = ""
    detail: str = ""
    ball: int = -1  # the ball's index in the scenario (pickup, touch); -1: none


@dataclass
class World:
    """The arena's physics, stepped by the commands the wheels act on."""
    scenario: Scenario
    sim: SimSettings
    time: float = 0.0
    pose: list[float] = field(default_factory=list)
    vel: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])  # forward, left, turn
    balls: list[SimBall] = field(default_factory=list)
    events: list[Event] = field(default_factory=list)
    path: list[tuple[float, float, float, float]] = field(default_factory=list)
    wall_hits: int = 0
    in_wall_contact: bool = False
    command: MotionCommand = STOP
    faults: Faults | None = None  # None: the ideal robot
    chassis_pitch: float = 0.0  # the body pitched nose-down by braking, rad
    _places: tuple[tuple[float, float], ...] | None = None  # every ball's place, while unmoved
    _floor: tuple[bool, ...] = ()  # ... and whether it is on the floor, alike

    ROLL_TIME_S = 0.3  # a rolling ball's speed decays with this time constant, s
    ROLL_MAX_MPS = 0.5  # a push sets a ball rolling at most this fast, m/s

    def __post_init__(self) -> None:
        self.pose = list(self.scenario.start)
        self.balls = [SimBall(b.color, b.x, b.y) for b in self.scenario.balls]
        x, y, yaw = self.pose
        self.path = [(0.0, x, y, yaw)]

    # -- what the summary counts ---------------------------------------------------------
    def count(self, color: str, state: str) -> int:
        """How many balls of ``color`` are in ``state``."""
        return sum(1 for b in self.balls if b.color == color and b.state == state)

    @property
    def red_touched(self) -> int:
        """How many red balls the body has touched."""
        return sum(1 for b in self.balls if b.color == "red" and b.touched)

    def ball_places(self) -> tuple[tuple[float, float], ...]:
        """Every ball's place, scenario order: the same tuple until a ball moves."""
        if self._places is None:
            self._places = tuple((b.x, b.y) for b in self.balls)
            self._floor = tuple(b.state == "floor" for b in self.balls)
        return self._places

    def balls_on_floor(self) -> tuple[bool, ...]:
        """Whether each ball lies on the floor, scenario order (as :meth:`ball_places`)."""
        self.ball_places()
        return self._floor

    @property
    def blue_total(self) -> int:
        """How many blue balls the arena holds."""
        return sum(1 for b in self.balls if b.color == "blue")

    def mouth(self) -> tuple[float, float]:
        """World position of the middle of the roller mouth."""
        x, y, yaw = self.pose
        ahead = self.sim.body_length_m / 2 - self.sim.mouth_depth_m / 2
        return (x + ahead * math.cos(yaw), y + ahead * math.sin(yaw))

    # -- one step ------------------------------------------------------------------------
    def step(self, cmd: MotionCommand, dt: float) -> None:
        """Moves the world on by ``dt`` under ``cmd``."""
        self.command = cmd
        sim = self.sim
        if self.faults is not None:  # what the wheels act on: late, less the dead band
            cmd = self.faults.command(cmd, self.time)
        target = (cmd.forward * sim.forward_full_mps, cmd.left * sim.lateral_full_mps,
                  math.radians(cmd.turn * sim.turn_full_deg_s))
        if self.faults is not None:
            target = self.faults.velocity(target)
        tau = sim.response_s(self.faults.p if self.faults is not None else None)
        k = 1.0 if tau == 0 else 1.0 - math.exp(-dt / tau)
        before = self.vel[0]
        self.vel = [v + k * (t - v) for v, t in zip(self.vel, target, strict=True)]
        if self.faults is not None and dt > 0:
            self.chassis_pitch = self.faults.chassis_pitch((self.vel[0] - before) / dt)
        x, y, yaw = self.pose
        mid = yaw + self.vel[2] * dt / 2
        nx = x + (self.vel[0] * math.cos(mid) - self.vel[1] * math.sin(mid)) * dt
        ny = y + (self.vel[0] * math.sin(mid) + self.vel[1] * math.cos(mid)) * dt
        nyaw = yaw + self.vel[2] * dt
        self.time += dt
        if self._inside(Pose2(nx, ny, nyaw)):
            self.pose = [nx, ny, nyaw]
            self.in_wall_contact = False
        else:  # the wall stops the body
            if not self.in_wall_contact:
                self.wall_hits += 1
                self.events.append(Event(self.time, "wall", x, y))
            self.in_wall_contact = True
            self.vel = [0.0, 0.0, 0.0]
        self._roll(dt)
        self._balls(cmd, dt)
        self._release(cmd)
        x, y, yaw = self.pose
        self.path.append((self.time, x, y, yaw))

    def corners(self, pose: Pose2) -> list[tuple[float, float]]:
        """The body's four corners at ``pose``, world frame."""
        hl, hw = self.sim.body_length_m / 2, self.sim.body_width_m / 2
        return [pose.apply((u, v)) for u in (-hl, hl) for v in (-hw, hw)]

    def _inside(self, pose: Pose2) -> bool:
        half = self.scenario.width / 2
        return all(0.0 <= cx <= self.scenario.length and -half <= cy <= half
                   for cx, cy in self.corners(pose))

    def _on_floor(self, x: float, y: float) -> tuple[float, float]:
        """(x, y) kept where a ball's centre can be: one radius inside every wall."""
        r, half = BALL_RADIUS_M, self.scenario.width / 2
        return min(max(x, r), self.scenario.length - r), min(max(y, -half + r), half - r)

    def _roll(self, dt: float) -> None:
        """Balls set rolling by a push roll on, slowing down, and stop at the walls."""
        r, decay = BALL_RADIUS_M, math.exp(-dt / self.ROLL_TIME_S)
        for ball in self.balls:
            if ball.state != "floor" or (ball.vx == 0.0 and ball.vy == 0.0):
                continue
            ball.x += ball.vx * dt
            ball.y += ball.vy * dt
            self._places = None
            ball.vx, ball.vy = ball.vx * decay, ball.vy * decay
            inside_x = r <= ball.x <= self.scenario.length - r
            inside_y = abs(ball.y) <= self.scenario.width / 2 - r
            ball.x, ball.y = self._on_floor(ball.x, ball.y)
            if not (inside_x and inside_y) or math.hypot(ball.vx, ball.vy) < 0.01:
                ball.vx = ball.vy = 0.0

    def _balls(self, cmd: MotionCommand, dt: float) -> None:
        body = Pose2(*self.pose)
        hl, hw = self.sim.body_length_m / 2, self.sim.body_width_m / 2
        mw, md, r = self.sim.mouth_width_m / 2, self.sim.mouth_depth_m, BALL_RADIUS_M
        down = cmd.lift < 0.5
        for index, ball in enumerate(self.balls):
            if ball.state != "floor":
                continue
            bx, by = body.relative((ball.x, ball.y))  # body frame
            in_channel = abs(by) <= mw and bx >= hl - md - r
            if down and in_channel and bx <= hl:
                ball.state = "carried"
                self._places = None
                self.events.append(Event(self.time, "pickup", ball.x, ball.y, ball.color,
                                         ball=index))
                continue
            if down and in_channel:
                continue  # in the opening, not yet taken in: the roller is open there
            px, py = max(-hl, min(hl, bx)), max(-hw, min(hw, by))  # nearest body point
            gap = math.hypot(bx - px, by - py)
            if gap >= r:
                continue
            if gap > 1e-9:
                nx, ny = (bx - px) / gap, (by - py) / gap
                bx, by = px + nx * r, py + ny * r
            else:  # centre inside the body: out along the shallowest side
                depth = {"x+": hl - bx, "x-": bx + hl, "y+": hw - by, "y-": by + hw}
                side = min(depth, key=depth.__getitem__)
                bx = hl + r if side == "x+" else -hl - r if side == "x-" else bx
                by = hw + r if side == "y+" else -hw - r if side == "y-" else by
            old = (ball.x, ball.y)
            ball.x, ball.y = body.apply((bx, by))
            self._places = None
            roll = self.faults.p.roll if self.faults is not None else 0.0
            if roll > 0 and dt > 0:  # a brushed ball rolls on, a little
                vx, vy = roll * (ball.x - old[0]) / dt, roll * (ball.y - old[1]) / dt
                speed = math.hypot(vx, vy)
                k = min(1.0, self.ROLL_MAX_MPS / speed) if speed > 0 else 0.0
                ball.vx, ball.vy = vx * k, vy * k
            ball.x, ball.y = self._on_floor(ball.x, ball.y)
            if not ball.touched:
                ball.touched = True
                self.events.append(Event(self.time, "touch", ball.x, ball.y, ball.color,
                                         ball=index))

    def _release(self, cmd: MotionCommand) -> None:
        carried = [b for b in self.balls if b.state == "carried"]
        if not carried or cmd.lift < 0.5 or cmd.roller < 0.5:
            return
        mx, my = self.mouth()
        (_, ya), (_, yb) = self.scenario.green
        at_basket = mx <= self.sim.release_zone_m and min(ya, yb) <= my <= max(ya, yb)
        yaw = self.pose[2]
        ahead = self.sim.body_length_m / 2 + BALL_RADIUS_M + 0.01
        delivered = 0
        self._places = None
        for ball in carried:
            if at_basket:
                ball.state, ball.x, ball.y = "delivered", mx, my
                delivered += 1
            else:  # dropped on the floor in front of the mouth
                ball.state = "floor"
                ball.x, ball.y = self._on_floor(self.pose[0] + ahead * math.cos(yaw),
                                                self.pose[1] + ahead * math.sin(yaw))
        kind = "release" if at_basket else "drop"
        self.events.append(Event(self.time, kind, mx, my,
                                 detail=f"{delivered} delivered of {len(carried)}"))
