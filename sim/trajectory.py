"""The top-down picture of a run.

Arena, balls, the planned order, the driven path, and where pick-ups, touches, wall hits and the
release happened.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np

from corral.perception.geometry import Cov, ellipse
from corral.sim.scenario import BALL_RADIUS_M
from corral.sim.world import World

PX_PER_M = 160
MARGIN = 40
BGR = {"blue": (200, 90, 20), "red": (40, 40, 220), "green": (40, 170, 40)}
PATH_BGR = (60, 60, 60)
BELIEVED_BGR = (200, 60, 200)  # magenta, dashed
PLAN_BGR = (150, 120, 210)
WHY_BGR = (160, 0, 160)  # where it believed it was when it went wrong
ELLIPSE_BGR = (0, 150, 255)  # the believed pose's 2σ ellipse, once a second


def _text(img: np.ndarray, text: str, at: tuple[int, int], scale: float = 0.5,
          color: tuple[int, int, int] = (30, 30, 30), thick: int = 1) -> None:
    cv2.putText(img, text, at, cv2.FONT_HERSHEY_SIMPLEX, scale, color, thick, cv2.LINE_AA)


def _width(world: World) -> int:
    """The picture's width in pixels: the arena's length and a margin each side."""
    return int(world.scenario.length * PX_PER_M) + 2 * MARGIN


class _Canvas:
    """The picture and the arena's world-to-pixel map."""

    def __init__(self, world: World, legend: int) -> None:
        scenario = world.scenario
        self.length, self.width = scenario.length, scenario.width
        self.w = _width(world)
        self.h = int(scenario.width * PX_PER_M) + 2 * MARGIN
        self.img = np.full((self.h + legend, self.w, 3), 255, np.uint8)
        self.r = max(3, int(BALL_RADIUS_M * PX_PER_M))

    def px(self, x: float, y: float) -> tuple[int, int]:
        """The pixel of world point (x, y)."""
        return (int(round(MARGIN + x * PX_PER_M)),
                int(round(MARGIN + (self.width / 2 - y) * PX_PER_M)))


def _draw_arena(canvas: _Canvas, world: World) -> None:
    """The floor, the walls with metre ticks, the basket, and the balls' start and end."""
    img, px, scenario, r = canvas.img, canvas.px, world.scenario, canvas.r
    corner, far_corner = px(0, scenario.width / 2), px(scenario.length, -scenario.width / 2)
    cv2.rectangle(img, corner, far_corner, (236, 240, 242), -1)
    cv2.rectangle(img, corner, far_corner, (40, 40, 40), 3)
    for m in range(1, int(scenario.length) + 1):  # metre ticks
        u, v = px(m, -scenario.width / 2)
        cv2.line(img, (u, v), (u, v + 6), (40, 40, 40), 1)
        _text(img, f"{m} m", (u - 12, v + 20), 0.4)
    (_, gy1), (_, gy2) = scenario.green
    cv2.line(img, px(0, gy1), px(0, gy2), (40, 170, 40), 6)  # the basket
    for b in scenario.balls:  # where each ball started
        cv2.circle(img, px(b.x, b.y), r, BGR[b.color], 1, cv2.LINE_AA)
    for g in scenario.green:
        cv2.circle(img, px(*g), r, BGR["green"], -1, cv2.LINE_AA)
    for ball in world.balls:  # where each ball ended (on the floor)
        if ball.state == "floor":
            cv2.circle(img, px(ball.x, ball.y), r, BGR[ball.color], -1, cv2.LINE_AA)


def _draw_plan(canvas: _Canvas, start: tuple[float, float],
               planned: Sequence[tuple[float, float]]) -> None:
    """The planned order, dashed, each stop numbered."""
    img, px = canvas.img, canvas.px
    plan_pts = [start, *planned, start]
    for a, b in zip(plan_pts, plan_pts[1:], strict=False):
        pa, pb = np.array(px(*a), float), np.array(px(*b), float)
        n = max(1, int(np.linalg.norm(pb - pa) / 12))
        for k in range(0, n, 2):
            p0 = pa + (pb - pa) * k / n
            p1 = pa + (pb - pa) * min(k + 1, n) / n
            cv2.line(img, tuple(p0.astype(int)), tuple(p1.astype(int)), PLAN_BGR, 2, cv2.LINE_AA)
    for i, p in enumerate(planned):
        u, v = px(*p)
        _text(img, str(i + 1), (u + 8, v - 8), 0.6, PLAN_BGR, 2)


def _draw_paths(canvas: _Canvas, world: World, believed: Sequence[tuple[float, float]]) -> None:
    """The true path, the believed one dashed, and the robot's final pose."""
    img, px = canvas.img, canvas.px
    pts = np.array([px(x, y) for _, x, y, _ in world.path], np.int32)
    if len(pts) > 1:
        cv2.polylines(img, [pts], False, PATH_BGR, 2, cv2.LINE_AA)
    guess = np.array([px(x, y) for x, y in believed], np.int32)
    for k in range(0, len(guess) - 1, 6):  # where the robot thought it was: the drift shows
        seg = guess[k:k + 4]
        if len(seg) > 1:
            cv2.polylines(img, [seg], False, BELIEVED_BGR, 2, cv2.LINE_AA)
    x, y, yaw = world.pose
    tip = px(x + 0.25 * np.cos(yaw), y + 0.25 * np.sin(yaw))
    cv2.arrowedLine(img, px(x, y), tip, (0, 0, 0), 2, cv2.LINE_AA, tipLength=0.35)


STALL_BGR = (160, 40, 160)  # where the progress guard saw a leg stall
MODEL_BGR = {"blue": (200, 90, 20), "red": (30, 30, 200)}  # the ball model's, at the end

EVENT_MARKERS = {"touch": ((0, 0, 230), cv2.MARKER_TILTED_CROSS, 16),
                 "wall": ((0, 140, 255), cv2.MARKER_TRIANGLE_UP, 16),
                 "release": ((0, 160, 0), cv2.MARKER_STAR, 20),
                 "drop": ((0, 0, 230), cv2.MARKER_STAR, 20)}


def _draw_events(canvas: _Canvas, world: World) -> None:
    """Pick-ups as rings; touches, wall hits, the release and drops as markers."""
    for e in world.events:
        p = canvas.px(e.x, e.y)
        if e.kind == "pickup":
            cv2.circle(canvas.img, p, canvas.r + 5, BGR.get(e.color, (0, 0, 0)), 2, cv2.LINE_AA)
        elif e.kind in EVENT_MARKERS:
            color, marker, size = EVENT_MARKERS[e.kind]
            cv2.drawMarker(canvas.img, p, color, marker, size, 2)


def _wrapped(text: str, width: int, scale: float) -> list[str]:
    """``text`` in lines that fit ``width`` pixels at ``scale``."""
    lines: list[str] = []
    for word in text.split(" "):
        line = f"{lines[-1]} {word}" if lines else word
        if lines and cv2.getTextSize(line, cv2.FONT_HERSHEY_SIMPLEX, scale, 1)[0][0] <= width:
            lines[-1] = line
        else:
            lines.append(word)
    return lines


def _draw_why(canvas: _Canvas, why: tuple[tuple[float, float], tuple[float, float] | None]
              ) -> None:
    """Where the run went wrong: a black ring where it truly was, magenta where it believed."""
    true, believed = why
    cv2.circle(canvas.img, canvas.px(*true), 16, (0, 0, 0), 2, cv2.LINE_AA)
    if believed is not None:
        cv2.line(canvas.img, canvas.px(*true), canvas.px(*believed), WHY_BGR, 1, cv2.LINE_AA)
        cv2.circle(canvas.img, canvas.px(*believed), 16, WHY_BGR, 2, cv2.LINE_AA)


def _draw_legend(canvas: _Canvas, title: list[str], with_believed: bool, why: bool,
                 ellipses: bool = False, model: bool = False) -> None:
    """The title and the legend, wrapped to the picture's width."""
    img, y0 = canvas.img, canvas.h + 18
    for k, line in enumerate(title):
        _text(img, line, (10, y0 + 20 * k), 0.5, (0, 0, 0), 1)
    y0 += 20 * (len(title) - 1)
    items = [("ball: hollow where it started, filled where it ended", (30, 30, 30)),
             ("planned order", PLAN_BGR), ("driven path (true)", PATH_BGR),
             *([("believed path (the robot's own pose)", BELIEVED_BGR)] if with_believed
               else []),
             *([("its 2-sigma ellipse, once a second", ELLIPSE_BGR)] if ellipses else []),
             ("pick-up: ring", (30, 30, 30)), ("touch: x", (0, 0, 230)),
             ("wall hit: triangle", (0, 140, 255)), ("release: star", (0, 160, 0)),
             ("progress guard, new route round: diamond", STALL_BGR),
             *([("why it failed: where it truly was (black ring), believed (magenta)",
                 WHY_BGR)] if why else []),
             *([("the ball model at the end: a dot and its 2-sigma ellipse per ball",
                 MODEL_BGR["blue"])] if model else [])]
    u, v = 10, y0 + 24
    for text, color in items:
        width = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, 0.4, 1)[0][0]
        if u + width > canvas.w - 10:
            u, v = 10, v + 18
        _text(img, text, (u, v), 0.4, color)
        u += width + 18


def draw_trajectory(world: World, planned: Sequence[tuple[float, float]], title: str,
                    path: str | Path,
                    believed: Sequence[tuple[float, float]] = (),
                    stalls: Sequence[tuple[float, float]] = (),
                    why: tuple[tuple[float, float], tuple[float, float] | None] | None = None,
                    ellipses: Sequence[tuple[tuple[float, float], Cov]] = (),
                    model: Sequence[tuple[str, tuple[float, float], Cov]] = ()) -> None:
    """Draws the run from above and writes it to ``path``.

    ``stalls``: where the progress guard saw a leg stall (its next route kept off them);
    ``why``: where a failed run went wrong, truly and as the robot believed (post-mortem);
    ``ellipses``: believed places with their covariance, drawn as 2σ ellipses;
    ``model``: the ball model's balls on the floor at the end (colour, place, covariance),
    each a 2σ ellipse in its colour around a dot: where it believed they lay.
    """
    lines = _wrapped(title, _width(world) - 20, 0.5)
    canvas = _Canvas(world, legend=70 + 20 * (len(lines) - 1) + (18 if why else 0) +
                     (18 if model else 0))
    _draw_arena(canvas, world)
    _draw_plan(canvas, world.scenario.start[:2], planned)
    _draw_paths(canvas, world, believed)
    for centre, cov in ellipses:
        major, minor, angle = ellipse(cov, 2.0)
        cv2.ellipse(canvas.img, canvas.px(*centre),
                    (max(1, round(major * PX_PER_M)), max(1, round(minor * PX_PER_M))),
                    -math.degrees(angle), 0, 360, ELLIPSE_BGR, 1, cv2.LINE_AA)
    for colour, centre, cov in model:
        major, minor, angle = ellipse(cov, 2.0)
        bgr = MODEL_BGR.get(colour, (0, 0, 0))
        cv2.ellipse(canvas.img, canvas.px(*centre),
                    (max(2, round(major * PX_PER_M)), max(2, round(minor * PX_PER_M))),
                    -math.degrees(angle), 0, 360, bgr, 1, cv2.LINE_AA)
        cv2.circle(canvas.img, canvas.px(*centre), 2, bgr, -1, cv2.LINE_AA)
    _draw_events(canvas, world)
    for x, y in stalls:
        cv2.drawMarker(canvas.img, canvas.px(x, y), STALL_BGR, cv2.MARKER_DIAMOND, 18, 2)
    if why is not None:
        _draw_why(canvas, why)
    _draw_legend(canvas, lines, len(believed) > 1, why is not None, bool(ellipses), bool(model))
    cv2.imwrite(str(path), canvas.img)
