"""What the tree read and did each tick, as the logs carry it: schema ``corral.tick/1``.

One record a tick, the same in ``ticks.jsonl`` and in run.mcap's ``/tick`` channel: the
inputs exactly as the tree got them (the clock, the link state, the Observation with every
detection, its capture stamp, its arrival and the floor), and what came out (the command
before and after the filters, each node's status changes, the pose, the learned drive).
Floats are written at full precision (JSON's shortest repr round-trips a float exactly), so
``corral replay`` can re-tick the tree on them and compare commands to the bit. The field
list is in docs/contracts.md.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from corral.perception.floor import FloorEstimate
from corral.perception.observation import COLORS, Ball, Observation
from corral.transport.codec import MotionCommand

TICK_SCHEMA = "corral.tick/1"  # each record of ticks.jsonl and of run.mcap's /tick
RUN_SCHEMA = "corral.run/1"  # run.mcap's /run: the settings and the origin, written once
SIM_ONLY = ("/pose/true", "/arena")  # the simulator's truth: a real robot's log has neither


def ball_json(ball: Ball) -> dict[str, float]:
    """One detection: its centre (robot frame, m), range (m), bearing (rad, left +), radius (px)."""
    return {"x": ball.x, "y": ball.y, "range": ball.range,
            "bearing": math.atan2(ball.y, ball.x), "radius_px": ball.radius_px}


def observation_json(obs: Observation | None) -> dict[str, Any] | None:
    """The Observation in full, every float exact."""
    if obs is None:
        return None
    floor = obs.floor
    return {"frame": obs.frame, "stamp": obs.stamp, "received": obs.received,
            **{c: [ball_json(b) for b in getattr(obs, c)] for c in COLORS},
            "hidden": obs.blue_hidden_behind,
            "floor": None if floor is None else {
                "pitch_rad": floor.pitch_rad, "roll_rad": floor.roll_rad,
                "height_m": floor.height_m, "source": floor.source, "inliers": floor.inliers}}


def observation_from_json(data: dict[str, Any] | None) -> Observation | None:
    """The Observation that :func:`observation_json` wrote, equal to the bit."""
    if data is None:
        return None
    f = data["floor"]
    floor = None if f is None else FloorEstimate(f["pitch_rad"], f["roll_rad"], f["height_m"],
                                                 f["source"], f["inliers"])
    balls = {c: tuple(Ball(float(b["x"]), float(b["y"]), float(b["range"]),
                           float(b["radius_px"])) for b in data[c]) for c in COLORS}
    return Observation(stamp=float(data["stamp"]), **balls, blue_hidden_behind=data["hidden"],
                       frame=int(data["frame"]), floor=floor,
                       received=None if data["received"] is None else float(data["received"]))


def confirmed_json(obs: Observation | None) -> dict[str, list[list[float]]] | None:
    """The confirmed balls (robot frame, m, to the mm): what the fit compares detections with."""
    if obs is None:
        return None
    return {c: [[round(b.x, 4), round(b.y, 4)] for b in getattr(obs, c)] for c in COLORS}


def command_json(cmd: MotionCommand) -> list[float]:
    """forward, left, turn, roller, lift: exact."""
    return [float(v) for v in cmd.values()]


def run_record(settings: Any, origin: str, scenario: str | None = None) -> dict[str, Any]:
    """run.mcap's ``/run``: the settings the run had, where it ran, the sim-only channels.

    ``corral replay`` rebuilds the settings from it; ``corral fit-world`` never reads the
    channels named in ``sim_only``.
    """
    return {"schema": RUN_SCHEMA, "tick_schema": TICK_SCHEMA, "origin": origin,
            "scenario": scenario, "settings": dataclasses.asdict(settings),
            "sim_only": list(SIM_ONLY) if origin == "sim" else []}
