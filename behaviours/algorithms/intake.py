"""How reliably the roller takes a ball in, by the speed it meets it: learned from sightings.

The roller may refuse a ball it meets too fast and knock it back out. The robot cannot
feel that; it sees it, when the refused ball rolls into view where the model keeps no
ball. So each speed band holds a Beta belief of the chance a ball met in it goes in: a
prior from ``behaviours.intake`` (what the user measured on the robot, as its weight in
pushes), then every push's outcome:

- refuted (a blue ball seen where a refused one would go): one refusal;
- not refuted once the camera had time to see a refused ball: the push is a soft count,
  P(in | not seen) in and the rest out, where a refused ball stays unseen
  ``unseen_refused`` of the time (the soft update of a hidden outcome).

A roller that refuses a ball at one speed refuses more at every faster speed, and likely
some at a little slower: a refusal counts fully in its band and the faster ones, and by
e^(-Δv / ``spread_mps``) in the slower ones. A ball taken in counts in its band and the
slower ones. Pure functions of the inputs: the ball model (behaviours/balls.py) feeds it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from corral.behaviours.settings import IntakeSettings
from corral.perception.geometry import Pose2

UNDER_EDGE = 0.95
"""A push aims at this times its band's fastest speed: the learned gain errs by a few per
cent, and a ball met just over the edge would count in the next band."""


@dataclass(frozen=True)
class IntakeBelief:
    """The roller's reliability per speed band (``/mission/contacts``): Beta(ins, outs) each."""

    edges: tuple[float, ...]  # each band's fastest meeting speed, m/s (slowest band first)
    ins: tuple[float, ...]  # pushes taken in, the prior's included
    outs: tuple[float, ...]  # pushes refused, the prior's included
    spread_mps: float

    @classmethod
    def prior(cls, s: IntakeSettings) -> IntakeBelief:
        """The belief before any push: ``prior_taken`` with the weight of ``prior_weight``."""
        return cls(s.bands_mps, tuple(p * w for p, w in zip(s.prior_taken, s.prior_weight,
                                                           strict=True)),
                   tuple((1 - p) * w for p, w in zip(s.prior_taken, s.prior_weight,
                                                     strict=True)), s.spread_mps)

    def band(self, speed: float) -> int:
        """The band of meeting speed ``speed``: the first whose edge is not below it."""
        return next((k for k, e in enumerate(self.edges) if speed <= e + 1e-9),
                    len(self.edges) - 1)

    def reliability(self, speed: float) -> tuple[float, float]:
        """The chance a ball met at ``speed`` goes in: the Beta's mean and σ."""
        k = self.band(speed)
        a, b = self.ins[k], self.outs[k]
        n = a + b
        return a / n, math.sqrt(a * b / (n * n * (n + 1)))

    def observe(self, speed: float, taken: float) -> IntakeBelief:
        """The belief after a push at ``speed`` that went in with weight ``taken`` (0 to 1)."""
        k = self.band(speed)
        ins, outs = list(self.ins), list(self.outs)
        for j, edge in enumerate(self.edges):
            if j <= k:
                ins[j] += taken
            near = 1.0 if j >= k else math.exp(-(self.edges[k] - edge) / self.spread_mps)
            outs[j] += (1.0 - taken) * near
        return IntakeBelief(self.edges, tuple(ins), tuple(outs), self.spread_mps)

    def fastest(self, want: float, top_mps: float) -> float:
        """The fastest meeting speed, at most ``top_mps``, whose reliability is ``want`` or more.

        The slowest band's edge if none is.
        """
        fine = [e for e in self.edges if e <= top_mps + 1e-9 and self.reliability(e)[0] >= want]
        if not fine:
            return min(self.edges[0] * UNDER_EDGE, top_mps)
        edge = max(fine)
        faster = [e for e in self.edges if e > edge]
        if top_mps <= edge or (faster and self.reliability(faster[0])[0] >= want):
            return top_mps  # every band up to the top is fine
        return edge * UNDER_EDGE

    def believed(self, speed: float, unseen_refused: float) -> float:
        """P(in | no refused ball seen) for a push at ``speed``."""
        r, _ = self.reliability(speed)
        return r / (r + (1.0 - r) * unseen_refused)


@dataclass(frozen=True)
class Contacts:
    """What the robot has learned of its contacts (``/mission/contacts``)."""

    intake: IntakeBelief  # the roller, by meeting speed
    roll_time_s: float  # the floor: a rolling ball's speed falls by e in this, s
    roll_time_sigma: float  # ... its σ in log τ

    def as_json(self) -> dict[str, object]:
        """The tick log's and the summary's ``contacts``: each band's mean and σ, the roll."""
        return {"bands_mps": list(self.intake.edges),
                "intake": [[round(v, 4) for v in self.intake.reliability(e)]
                           for e in self.intake.edges],
                "roll_time_s": round(self.roll_time_s, 4),
                "roll_time_sigma_log": round(self.roll_time_sigma, 4)}


@dataclass(frozen=True)
class CountedPush:
    """One push of ``corral calibrate-intake``: its slot, its meeting speed, what the camera saw.

    ``outcome``: ``in`` (no ball seen refused, and the ball came out when let out),
    ``refused`` (seen ahead of or beside the mouth after the push) or ``unclear`` (neither:
    the ball lost; not counted). ``began``: when the push began, the controller's clock, s.
    """

    slot: int
    speed_mps: float
    outcome: str
    began: float


@dataclass(frozen=True)
class PushStart:
    """Where a push of ``corral calibrate-intake`` began (``/calibration/push_origin``).

    ``began`` on the controller's clock, s; ``pose`` in the travel's frame; ``others``: the
    other blue things in view then (the travel's frame, m): a distractor still there after
    the push is not the ball refused.
    """

    began: float
    pose: Pose2
    others: tuple[tuple[float, float], ...] = ()
    ball: tuple[float, float] | None = None  # where its ball was first seen (travel frame)


def measured(prior: IntakeBelief, pushes: list[CountedPush]) -> IntakeBelief:
    """The belief after the pushes the camera counted, each a whole in or out."""
    belief = prior
    for push in pushes:
        if push.outcome != "unclear":
            belief = belief.observe(push.speed_mps, 1.0 if push.outcome == "in" else 0.0)
    return belief


def push_speed_mps(learned: Contacts | None, want: float, top_mps: float) -> float:
    """The ground speed a push meets its ball at, m/s.

    The fastest, at most ``top_mps``, that the learned roller takes in ``want`` of the time
    (``top_mps`` before anything is learned).
    """
    return top_mps if learned is None else learned.intake.fastest(want, top_mps)
