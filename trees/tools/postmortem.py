"""Why a simulated run failed: one class from a fixed list, and one line of evidence.

A post-mortem reads the simulator's truth (the world's events, the true pose) beside what
the controller believed each tick (its pose, the red balls it remembered, the leaf that
was driving). It explains a run and decides nothing, so it may read what no behaviour can.

The classes, in the order they are tried (the first that holds is the run's):

======================== ===========================================================
``red collected``        a red ball went into the mouth
``red touched``          the body touched a red ball (the node driving, or a filter)
``wall hit``             the body hit a wall
``gave up``              the tree returned FAILURE: which leaf, after what
``time limit``           the time ran out: the stage where the time went
``home short: lost after``    a blue ball was taken in, then dropped outside the basket
``home short: spilled``       a blue ball let go at the basket bounced back onto the floor
``home short: refused``       the roller refused a blue ball (knocked it back out); never in
``home short: knocked``       a blue ball knocked on by another ball; never taken in
``home short: not taken in``  a blue ball was pushed but never taken in
``home short: not found``     a blue ball was never reached
``other``                none of these (a defect of the post-mortem: it should not occur)
======================== ===========================================================
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from corral.behaviours.algorithms.intake import Contacts
from corral.perception.geometry import Pose2, nearest_on_box, sigma_max, within_sigmas
from corral.sim.contacts import push_in, roll_time_s
from corral.sim.scenario import BALL_RADIUS_M
from corral.sim.world import Event, World

CLASSES = ("red collected", "red touched", "wall hit", "gave up", "time limit",
           "home short: lost after", "home short: spilled", "home short: refused",
           "home short: knocked", "home short: not taken in", "home short: not found", "other")
"""Every class a post-mortem gives, in the order they are tried."""


@dataclass(frozen=True)
class TickTrace:
    """What the controller was doing and believed at one tick: references only, no copies.

    ``at`` is the simulator's path point at the tick (t, x, y, yaw); the rest is the
    controller's own, as the blackboard and the runner hold it.
    """

    t: float
    leaf: str  # the deepest RUNNING behaviour after the tick
    doing: str  # its feedback message
    stage: str
    believed: tuple[float, float, float] | None  # /pose, world frame
    at: tuple[float, float, float, float]  # the world's path point: (t, x, y, yaw)
    red_memory: tuple[tuple[float, float], ...]  # robot frame, as /perception/red_memory holds it
    filtered: tuple[str, ...]  # the command filters that changed this tick's command
    held: int  # balls believed held or let go into the basket or let go into the basket
    balls: tuple[tuple[float, float], ...] = ()  # every ball's true place, scenario order
    on_floor: tuple[bool, ...] = ()  # ... and whether it lies on the floor
    cov: tuple[tuple[float, ...], ...] | None = None  # /pose's covariance (x, y, yaw)
    model: tuple = ()  # the ball model's balls (BallEstimate), /mission/balls

    @property
    def true(self) -> tuple[float, float, float]:
        """The simulator's pose at the tick (x, y, yaw), world frame."""
        return (self.at[1], self.at[2], self.at[3])


@dataclass(frozen=True)
class PostMortem:
    """A failed run's class (one of CLASSES) and its one line of evidence."""

    kind: str
    evidence: str
    true_at: tuple[float, float] | None = None  # where the robot truly was when it went wrong
    believed_at: tuple[float, float] | None = None  # ... and where it believed it was

    def line(self) -> str:
        """The summary's ``reason``: the class, then the evidence."""
        return f"{self.kind}: {self.evidence}"

    def as_json(self) -> dict[str, str]:
        """The summary's ``failure`` object."""
        return {"class": self.kind, "evidence": self.evidence}


def _gap(pose: Sequence[float], point: tuple[float, float], half_length: float,
         half_width: float) -> float:
    """Clearance between the body at ``pose`` and a ball centred at ``point``, m (0: touching)."""
    local = Pose2(*pose).relative(point)
    near = nearest_on_box(local, half_length, half_width)
    return max(0.0, math.dist(local, near) - BALL_RADIUS_M)


def _index_at(trace: Sequence[TickTrace], t: float) -> int:
    """The index of the tick whose command was running when the world stepped to ``t``."""
    return max(0, sum(1 for k in trace if k.t < t - 1e-9) - 1)


def _at(trace: Sequence[TickTrace], t: float) -> TickTrace:
    """The tick whose command was running when the world stepped to ``t``."""
    return trace[_index_at(trace, t)]


def _where(tick: TickTrace) -> dict[str, tuple[float, float] | None]:
    """The PostMortem's places: the tick's true and believed positions."""
    return {"true_at": (tick.true[0], tick.true[1]),
            "believed_at": None if tick.believed is None else (tick.believed[0],
                                                               tick.believed[1])}


def _pose_error(tick: TickTrace) -> str:
    if tick.believed is None:
        return "no pose"
    return f"pose {math.dist(tick.believed[:2], tick.true[:2]):.2f} m wrong"


def _driver(tick: TickTrace) -> str:
    """Who drove: the leaf, and the filters that changed its command."""
    return tick.leaf + (f" (changed by {', '.join(tick.filtered)})" if tick.filtered else "")


def _red_touched(event: Event, trace: Sequence[TickTrace], half: tuple[float, float]
                 ) -> PostMortem:
    tick = _at(trace, event.t)
    truly = _gap(tick.true, (event.x, event.y), *half)
    believed = "not remembered"
    if tick.believed is not None:  # the remembered red ball nearest where this one truly is
        here = Pose2(*tick.believed).relative((event.x, event.y))
        near = min(tick.red_memory, key=lambda p: math.dist(p, here), default=None)
        if near is not None and math.dist(near, here) < 0.5:
            believed = f"believed {_gap((0.0, 0.0, 0.0), near, *half):.2f} m off it"
    return PostMortem("red touched", f"during {_driver(tick)} at {event.t:.1f} s: {believed}, "
                                     f"truly {truly:.2f} m ({_pose_error(tick)})",
                      **_where(tick))


def _wall_hit(world: World, event: Event, trace: Sequence[TickTrace]) -> PostMortem:
    tick = _at(trace, event.t)
    believed = "no pose"
    if tick.believed is not None:
        length, width = world.scenario.length, world.scenario.width / 2
        gap = min(min(x, length - x, y + width, width - y)
                  for x, y in world.corners(Pose2(*tick.believed)))
        believed = f"believed {gap:.2f} m from the wall"
    hits = f"{world.wall_hits} hit{'s' if world.wall_hits > 1 else ''}, the first "
    return PostMortem("wall hit", f"{hits}during {_driver(tick)} at {event.t:.1f} s: "
                                  f"{believed} ({_pose_error(tick)})", **_where(tick))


def _short(world: World, trace: Sequence[TickTrace], half: tuple[float, float]
           ) -> PostMortem | None:
    """Why fewer than every blue ball went in: the first missing ball's story."""
    events, believed = world.events, (trace[-1].held if trace else 0)
    blue = [i for i, b in enumerate(world.balls) if b.color == "blue"]
    for number, index in enumerate(blue, start=1):
        ball = world.balls[index]
        if ball.state == "delivered":
            continue
        tag = f"blue ball {number}"
        picked = next((e for e in events if e.kind == "pickup" and e.ball == index), None)
        if ball.state == "carried":
            return PostMortem("home short: lost after",
                              f"{tag} taken in at {picked.t if picked else 0.0:.1f} s and still "
                              f"held at the end, not released into the basket; the robot "
                              f"believed it held {believed}")
        spill = next((e for e in events if e.kind == "spill" and picked is not None
                      and e.t >= picked.t), None)
        if spill is not None:
            return PostMortem("home short: spilled",
                              f"{tag} let go at the basket at {spill.t:.1f} s bounced back out "
                              f"onto the floor ({spill.detail}); the robot believed it held "
                              f"{believed}")
        if picked is not None:
            drop = next((e for e in events if e.kind == "drop" and e.t >= picked.t), None)
            where = (f"dropped at ({drop.x:.2f}, {drop.y:.2f}) at {drop.t:.1f} s, outside the "
                     "basket") if drop is not None else "lost"
            return PostMortem("home short: lost after",
                              f"{tag} taken in at {picked.t:.1f} s, {where}")
        refused = [e for e in events if e.kind == "refuse" and e.ball == index]
        if refused:
            tick = _at(trace, refused[0].t)
            return PostMortem("home short: refused",
                              f"{tag}: the roller refused it {len(refused)} time"
                              f"{'s' if len(refused) > 1 else ''}, first at {refused[0].t:.1f} s "
                              f"({refused[0].detail}) during {_driver(tick)}; at the end at "
                              f"({ball.x:.2f}, {ball.y:.2f}); the robot believed it held "
                              f"{believed}", **_where(tick))
        knock = next((e for e in events if e.kind == "knock" and e.ball == index), None)
        if knock is not None:
            return PostMortem("home short: knocked",
                              f"{tag} knocked at {knock.t:.1f} s {knock.detail}, to "
                              f"({ball.x:.2f}, {ball.y:.2f}) at the end, never taken in; the "
                              f"robot believed it held {believed}")
        if ball.touched:
            return PostMortem("home short: not taken in", _pushed(number, index, world, trace,
                                                                  believed))
        nearest = min((_gap(k.true, (ball.x, ball.y), *half) for k in trace), default=math.inf)
        return PostMortem("home short: not found",
                          f"{tag} at ({ball.x:.2f}, {ball.y:.2f}) never reached (nearest "
                          f"{nearest:.2f} m); the robot believed it held {believed}")
    return None


def _pushed(number: int, index: int, world: World, trace: Sequence[TickTrace],
            believed: int) -> str:
    """A pushed ball left on the floor: where it lay as the push ended, the push's length."""
    touch = next((e for e in world.events if e.kind == "touch" and e.ball == index), None)
    when = touch.t if touch is not None else 0.0
    at = _index_at(trace, when)
    if trace[at].stage != "push":
        return (f"blue ball {number} brushed at {when:.1f} s during {_driver(trace[at])}, not "
                f"a push; never taken in; the robot believed it held {believed}")
    first = last = at
    while first > 0 and trace[first - 1].stage == "push":
        first -= 1
    while last + 1 < len(trace) and trace[last + 1].stage == "push":
        last += 1
    start, end = trace[first], trace[last]
    place = end.balls[index] if end.balls else (world.balls[index].x, world.balls[index].y)
    local = Pose2(*end.true).relative(place)
    ahead = local[0] - world.sim.body_length_m / 2 - BALL_RADIUS_M
    moved = "no pose" if start.believed is None or end.believed is None else \
        f"{math.dist(start.believed[:2], end.believed[:2]):.2f} m by its pose"
    return (f"blue ball {number}: the push from {start.t:.1f} s ended at {end.t:.1f} s with "
            f"it {100 * ahead:.0f} cm ahead of the mouth, {100 * local[1]:+.0f} cm aside (the "
            f"mouth takes ±{50 * world.sim.mouth_width_m:.0f} cm; pushed {moved}, "
            f"{math.dist(start.true[:2], end.true[:2]):.2f} m truly); the robot believed it "
            f"held {believed}")


def post_mortem(world: World, trace: Sequence[TickTrace], status: str,
                stages: dict[str, float], time_limit_s: float) -> PostMortem:
    """The class and evidence of a failed run, from its world and the controller's trace.

    ``status`` is the tree's last status; ``stages`` the seconds each stage ran.
    """
    half = (world.sim.body_length_m / 2, world.sim.body_width_m / 2)
    events = world.events
    red_in = next((e for e in events if e.kind == "pickup" and e.color == "red"), None)
    if red_in is not None:
        tick = _at(trace, red_in.t)
        return PostMortem("red collected", f"during {_driver(tick)} at {red_in.t:.1f} s, at "
                                           f"({red_in.x:.2f}, {red_in.y:.2f}) "
                                           f"({_pose_error(tick)})", **_where(tick))
    touch = next((e for e in events if e.kind == "touch" and e.color == "red"), None)
    if touch is not None:
        return _red_touched(touch, trace, half)
    wall = next((e for e in events if e.kind == "wall"), None)
    if wall is not None:
        return _wall_hit(world, wall, trace)
    delivered = world.count("blue", "delivered")
    if status == "FAILURE":
        last = trace[-2] if len(trace) > 1 else trace[-1]
        return PostMortem("gave up", f"{last.leaf} failed at {last.t:.1f} s after "
                                     f"'{last.doing}' ({delivered} of {world.blue_total} "
                                     "delivered)", **_where(last))
    if world.time >= time_limit_s - 1e-9:
        stage, seconds = max(stages.items(), key=lambda kv: kv[1], default=("none", 0.0))
        return PostMortem("time limit", f"{seconds:.1f} s of {time_limit_s:g} in {stage}; "
                                        f"at the end {trace[-1].leaf}: '{trace[-1].doing}' "
                                        f"({delivered} of {world.blue_total} delivered)",
                          **_where(trace[-1]))
    short = _short(world, trace, half)
    if short is not None:
        return short
    return PostMortem("other", f"{delivered} of {world.blue_total} delivered, "
                               f"{world.wall_hits} wall hits, tree {status}")


def ball_honesty(trace: Sequence[TickTrace], colours: Sequence[str]) -> dict[str, float] | None:
    """How honest the ball model's covariances were over a run.

    On every tick, the true balls on the floor that the model has seen (``colours``: the
    scenario's, in its order) and the model's balls on the floor are paired one to one,
    nearest first, by colour. A pair counts inside when the true ball lies inside the
    model ball's 2σ ellipse (an honest Gaussian: 86.5 %); a true ball the model holds
    nowhere on the floor (missed, or believed taken in) and a model ball with no true one
    (a phantom) count outside. Returns the share inside and the count.
    """
    inside = total = 0
    seen: set[int] = set()  # true balls the model has held: before that, not its miss
    for t in trace:
        floor = [b for b in t.model if b.state != "in"]
        for colour in set(colours):
            true = [(k, p) for k, (p, c, on) in enumerate(zip(t.balls, colours, t.on_floor,
                                                               strict=False))
                    if c == colour and on]
            mine = [b for b in floor if b.colour == colour]
            pairs = sorted((math.dist(p, b.xy), k, j) for k, p in true
                           for j, b in enumerate(mine))
            used_true: set[int] = set()
            used_mine: set[int] = set()
            for _, k, j in pairs:
                if k in used_true or j in used_mine:
                    continue
                used_true.add(k)
                used_mine.add(j)
                seen.add(k)
                b, p = mine[j], t.balls[k]
                inside += within_sigmas(b.cov, (p[0] - b.x, p[1] - b.y), 2.0)
            total += len(used_true) + (len(mine) - len(used_mine)) + \
                sum(1 for k, _ in true if k not in used_true and k in seen)
    return None if not total else {"in_2sigma": round(inside / total, 4), "ticks": total}


def pose_honesty(trace: Sequence[TickTrace]) -> dict[str, float] | None:
    """How honest the pose's covariance was over a run.

    The share of ticks whose true position lay inside the 2σ ellipse (an honest Gaussian:
    86.5 %), the median and largest σ, and the median error.
    """
    ticks = [(t.cov, (t.true[0] - t.believed[0], t.true[1] - t.believed[1]))
             for t in trace if t.cov is not None and t.believed is not None]
    if not ticks:
        return None
    inside = sum(within_sigmas(cov, error, 2.0) for cov, error in ticks)
    sigmas = sorted(sigma_max(cov) for cov, _ in ticks)
    errors = sorted(math.hypot(*error) for _, error in ticks)
    return {"in_2sigma": round(inside / len(ticks), 4),
            "sigma_m_median": round(sigmas[len(sigmas) // 2], 4),
            "sigma_m_max": round(sigmas[-1], 4),
            "error_m_median": round(errors[len(errors) // 2], 4)}


def contact_honesty(learned: Contacts | None, world: World, speed_mps: float, run_on_m: float,
                    pushes: int = 40) -> dict[str, Any] | None:
    """What the robot learned of its contacts against the world's truth, at the end of a run.

    The roller's reliability at ``speed_mps``, the speed it would push at now (its band's
    learned mean and σ, and the share of ``pushes`` balls the world takes in at that
    speed, each run on ``run_on_m``), and the floor's roll time (learned, its σ in log τ,
    the world's); each within its 2σ or not.
    """
    if learned is None:
        return None
    profile = world.faults.p if world.faults is not None else None
    mean, sigma = learned.intake.reliability(speed_mps)
    truth = push_in(world.sim, profile, speed_mps, pushes, world.scenario.seed, run_on_m)
    tau = roll_time_s(profile)
    log_error = abs(math.log(learned.roll_time_s) - math.log(tau))
    return {"speed_mps": round(speed_mps, 3), "intake": round(mean, 4),
            "intake_sigma": round(sigma, 4), "intake_truth": round(truth, 4),
            "intake_in_2sigma": abs(mean - truth) <= 2 * sigma,
            "roll_time_s": round(learned.roll_time_s, 4),
            "roll_time_sigma_log": round(learned.roll_time_sigma, 4),
            "roll_time_truth_s": round(tau, 4),
            "roll_in_2sigma": log_error <= 2 * learned.roll_time_sigma}
