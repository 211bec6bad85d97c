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
    lift: float = 0.0  # where the lift is: 0 down (the mouth takes balls in) to 1 up
    letting_out_since: float | None = None  # when the roller was last told to let balls out
    _next_out: float | None = None  # when the next released ball leaves the mouth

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
    def place(self, index: int, x: float, y: float) -> None:
        """A hand puts ball ``index`` down at (x, y), at rest on the floor (from anywhere)."""
        ball = self.balls[index]
        ball.state, ball.vx, ball.vy = "floor", 0.0, 0.0
        ball.x, ball.y = self._on_floor(x, y)
        self._places = None
        self.events.append(Event(self.time, "placed", ball.x, ball.y, ball.color, ball=index))

    def carry(self, x: float, y: float, yaw: float) -> None:
        """A hand lifts the robot and sets it down at (x, y), facing ``yaw``, at rest."""
        self.pose, self.vel = [x, y, yaw], [0.0, 0.0, 0.0]
        self._places = None
        self.events.append(Event(self.time, "carried", x, y))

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
        self._mechanism(cmd, dt)
        self._roll(dt)
        self._balls(dt)
        self._knock()
        self._release()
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

    def _contact(self, name: str) -> float:
        """The profile's contact setting ``name`` (0 without faults: the perfect contact)."""
        return float(getattr(self.faults.p, name)) if self.faults is not None else 0.0

    @property
    def roll_time_s(self) -> float:
        """On this floor a rolling ball's speed falls by e in this long, s."""
        return self._contact("roll_time_s") or self.ROLL_TIME_S

    @property
    def roll_max_mps(self) -> float:
        """A brush sets a ball rolling at most this fast, m/s."""
        return self._contact("roll_max_mps") or self.ROLL_MAX_MPS

    def _mechanism(self, cmd: MotionCommand, dt: float) -> None:
        """The lift moves toward its command over its travel time; the roller turns."""
        travel, target = self._contact("lift_travel_s"), 1.0 if cmd.lift >= 0.5 else 0.0
        step = 1.0 if travel <= 0 else dt / travel
        self.lift = min(target, self.lift + step) if target > self.lift else \
            max(target, self.lift - step)
        if cmd.roller < 0.5:
            self.letting_out_since = None
        elif self.letting_out_since is None:
            self.letting_out_since = self.time

    @property
    def mouth_down(self) -> bool:
        """The lift is down: the roller takes in a ball whose centre crosses it."""
        return self.lift <= 1e-9

    def letting_out(self) -> bool:
        """The lift is up and the roller has turned to let balls out."""
        since = self.letting_out_since
        return self.lift >= 1.0 - 1e-9 and since is not None and \
            self.time - since >= self._contact("roller_travel_s") - 1e-9

    def _roll(self, dt: float) -> None:
        """Balls set rolling by a push roll on, slowing down, and stop at the walls."""
        r, decay = BALL_RADIUS_M, math.exp(-dt / self.roll_time_s)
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

    def _refused(self, index: int, ball: SimBall, body: Pose2, by: float) -> bool:
        """Whether the roller refuses the ball whose centre crossed it; if so, knocks it out.

        Met at the mouth's speed toward it, ``by`` off the middle: refused, the ball leaves
        the roller line at the body's speed plus ``bounce`` times that, ahead and toward
        its side.
        """
        if self.faults is None:
            return False
        hl, mw = self.sim.body_length_m / 2, self.sim.mouth_width_m / 2
        c, s = math.cos(body.yaw), math.sin(body.yaw)
        meet = max(0.0, self.vel[0] - (ball.vx * c + ball.vy * s))
        off = abs(by) / mw
        if not self.faults.refuses(meet, off):
            return False
        side = math.copysign(off, by)
        ux, uy = 1.0 / math.hypot(1.0, side), side / math.hypot(1.0, side)
        out = self.faults.p.bounce * meet
        fx, fy = self.vel[0] + out * ux, self.vel[1] + out * uy  # body frame
        ball.x, ball.y = self._on_floor(*body.apply((hl + BALL_RADIUS_M, by)))
        ball.vx, ball.vy = c * fx - s * fy, s * fx + c * fy
        self._places = None
        self.events.append(Event(self.time, "refuse", ball.x, ball.y, ball.color,
                                 detail=f"met at {meet:.2f} m/s, {off:.2f} off", ball=index))
        return True

    def _balls(self, dt: float) -> None:
        body = Pose2(*self.pose)
        hl, hw = self.sim.body_length_m / 2, self.sim.body_width_m / 2
        mw, md, r = self.sim.mouth_width_m / 2, self.sim.mouth_depth_m, BALL_RADIUS_M
        down = self.mouth_down
        for index, ball in enumerate(self.balls):
            if ball.state != "floor":
                continue
            bx, by = body.relative((ball.x, ball.y))  # body frame
            in_channel = abs(by) <= mw and bx >= hl - md - r
            if down and in_channel and bx <= hl and self._refused(index, ball, body, by):
                continue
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
                k = min(1.0, self.roll_max_mps / speed) if speed > 0 else 0.0
                ball.vx, ball.vy = vx * k, vy * k
            ball.x, ball.y = self._on_floor(ball.x, ball.y)
            if not ball.touched:
                ball.touched = True
                self.events.append(Event(self.time, "touch", ball.x, ball.y, ball.color,
                                         ball=index))

    def _knock(self) -> None:
        """Balls on the floor that overlap knock each other apart (``knock``: 0 pass through).

        Equal balls: each is moved out by half the overlap along the line of centres, and
        their closing speed along it is turned round, ``knock`` of it kept.
        """
        e, r = self._contact("knock"), BALL_RADIUS_M
        if e <= 0:
            return
        floor = [(i, b) for i, b in enumerate(self.balls) if b.state == "floor"]
        for k, (i, a) in enumerate(floor):
            for j, b in floor[k + 1:]:
                dx, dy = b.x - a.x, b.y - a.y
                d = math.hypot(dx, dy)
                if d >= 2 * r or d < 1e-9:
                    continue
                nx, ny = dx / d, dy / d
                push = (2 * r - d) / 2
                a.x, a.y = self._on_floor(a.x - nx * push, a.y - ny * push)
                b.x, b.y = self._on_floor(b.x + nx * push, b.y + ny * push)
                self._places = None
                closing = (a.vx - b.vx) * nx + (a.vy - b.vy) * ny
                if closing > 0:
                    dv = (1 + e) * closing / 2
                    a.vx, a.vy = a.vx - dv * nx, a.vy - dv * ny
                    b.vx, b.vy = b.vx + dv * nx, b.vy + dv * ny
                    self.events.append(Event(self.time, "knock", b.x, b.y, b.color,
                                             detail=f"by the {a.color} ball {i}", ball=j))

    def _release(self) -> None:
        """Balls leave the mouth while it lets them out: all at once, or one by one.

        At the basket a ball is delivered (or, ``release_spill`` of the time, bounces off the
        rim back onto the floor beside the body, rolling away from the wall); elsewhere it
        drops in front of the mouth.
        """
        carried = [b for b in self.balls if b.state == "carried"]
        if not carried or not self.letting_out():
            self._next_out = None
            return
        interval = self._contact("release_interval_s")
        if self._next_out is None:
            self._next_out = self.time + interval
        if self.time < self._next_out - 1e-9:
            return
        self._next_out += interval
        leaving = carried if interval <= 0 else carried[:1]
        mx, my = self.mouth()
        (_, ya), (_, yb) = self.scenario.green
        at_basket = mx <= self.sim.release_zone_m and min(ya, yb) <= my <= max(ya, yb)
        yaw = self.pose[2]
        ahead = self.sim.body_length_m / 2 + BALL_RADIUS_M + 0.01
        delivered = 0
        self._places = None
        for ball in leaving:
            spilled = at_basket and self.faults is not None and self.faults.spills()
            if at_basket and not spilled:
                ball.state, ball.x, ball.y = "delivered", mx, my
                delivered += 1
            elif spilled:  # bounced off the basket's rim, out past the body's side
                side = 1.0 if self.faults is not None and self.faults.contact_rng.random() < 0.5 \
                    else -1.0
                out = self.sim.body_width_m / 2 + BALL_RADIUS_M + 0.02
                ball.state = "floor"
                ball.x, ball.y = self._on_floor(mx - out * side * math.sin(yaw),
                                                my + out * side * math.cos(yaw))
                ball.vx, ball.vy = -0.3 * math.cos(yaw), -0.3 * math.sin(yaw)  # away from the wall
            else:  # dropped on the floor in front of the mouth
                ball.state = "floor"
                ball.x, ball.y = self._on_floor(self.pose[0] + ahead * math.cos(yaw),
                                                self.pose[1] + ahead * math.sin(yaw))
        kind = "release" if at_basket and delivered == len(leaving) else \
            "spill" if at_basket else "drop"
        self.events.append(Event(self.time, kind, mx, my,
                                 detail=f"{delivered} delivered of {len(leaving)}"))
