"""One moment of a run.mcap as a picture, laid out like the Foxglove layout.

One moment of a run.mcap as a picture, laid out like docs/foxglove-layout.json: the
arena from above (walls, balls, the true and the believed robot, what it detected), the
camera image with its detections, and the tree's running path with the command sent.

For a README or an issue, where a person cannot open Foxglove:
    python -m corral.trees.logs.snapshot runs/seed-1/run.mcap --at 12 --out moment.png
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

import cv2
import numpy as np
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from corral.perception.geometry import Pose2

BGR = {"blue": (230, 120, 30), "red": (40, 40, 220), "green": (60, 170, 40)}
TOPICS = ("/camera/image", "/camera/detections", "/arena", "/detections", "/pose/believed",
          "/pose/true", "/tree", "/command")


def moment(path: Path, at_s: float) -> dict[str, Any]:
    """The last message of each topic at or before ``at_s`` (decoded)."""
    last: dict[str, Any] = {}
    limit = round(at_s * 1e9)
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, message in reader.iter_messages(topics=list(TOPICS), ending_at=limit):
            last[channel.topic] = (channel, message)
    out: dict[str, Any] = {}
    for topic, (channel, message) in last.items():
        if channel.message_encoding == "json":
            out[topic] = json.loads(message.data)
        else:
            out[topic] = _decode(path, topic, message.log_time)
    return out


def _decode(path: Path, topic: str, log_time: int) -> Any:
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, _, _, decoded in reader.iter_decoded_messages(
                topics=[topic], starting_at=log_time, ending_at=log_time):
            return decoded
    return None


def _color_of(rgba: Any) -> tuple[int, int, int]:
    """The ball colour nearest a logged RGBA."""
    rgb = np.array([rgba.r, rgba.g, rgba.b])
    ref = {"blue": (0.1, 0.3, 1.0), "red": (1.0, 0.15, 0.1), "green": (0.1, 0.8, 0.2)}
    name = min(ref, key=lambda k: float(np.sum((rgb - np.array(ref[k])) ** 2)))
    return BGR[name]


def _top_view(m: dict[str, Any], length: float, width: float, px: int = 140) -> np.ndarray:
    pad = 20
    img = np.full((int(width * px) + 2 * pad, int(length * px) + 2 * pad, 3), 245, np.uint8)

    def to_px(x: float, y: float) -> tuple[int, int]:
        return int(pad + x * px), int(pad + (width / 2 - y) * px)
    cv2.rectangle(img, to_px(0, width / 2), to_px(length, -width / 2), (40, 40, 40), 3)
    arena = m.get("/arena")
    for entity in (arena.entities if arena is not None else ()):
        for s in entity.spheres:
            cv2.circle(img, to_px(s.pose.position.x, s.pose.position.y), 6,
                       _color_of(s.color), -1, cv2.LINE_AA)

    def pose2(pose: Any) -> Pose2:
        q = pose.orientation
        return Pose2(pose.position.x, pose.position.y, 2 * math.atan2(q.z, q.w))

    def robot(pose: Any, colour: tuple[int, int, int], dashed: bool) -> None:
        body = pose2(pose)
        corners = [to_px(*body.apply((u, v)))
                   for u, v in ((0.2, 0.15), (0.2, -0.15), (-0.2, -0.15), (-0.2, 0.15))]
        cv2.polylines(img, [np.array(corners)], True, colour, 1 if dashed else 2, cv2.LINE_AA)
        cv2.line(img, to_px(*body.xy), to_px(*body.apply((0.25, 0.0))), colour, 2, cv2.LINE_AA)
    if "/pose/true" in m:
        robot(m["/pose/true"].pose, (30, 30, 30), False)
    if "/pose/believed" in m:
        pose = m["/pose/believed"].pose
        robot(pose, (200, 40, 200), True)
        believed = pose2(pose)
        for entity in getattr(m.get("/detections"), "entities", ()):
            for sphere in entity.spheres:  # robot frame, placed by the believed pose
                at = believed.apply((sphere.pose.position.x, sphere.pose.position.y))
                cv2.circle(img, to_px(*at), 10, _color_of(sphere.color), 2, cv2.LINE_AA)
    return img


def picture(path: Path, at_s: float, length: float = 5.0, width: float = 3.0) -> np.ndarray:
    """One moment of a run.mcap, at ``at_s`` seconds, as an image."""
    m = moment(path, at_s)
    top = _top_view(m, length, width)
    cam = None if "/camera/image" not in m else \
        cv2.imdecode(np.frombuffer(m["/camera/image"].data, np.uint8), cv2.IMREAD_COLOR)
    if cam is not None:
        for circle in getattr(m.get("/camera/detections"), "circles", ()):
            cv2.circle(cam, (int(circle.position.x), int(circle.position.y)),
                       max(3, int(circle.diameter / 2)), _color_of(circle.outline_color), 2,
                       cv2.LINE_AA)
    else:
        cam = np.full((360, 640, 3), 200, np.uint8)
        cv2.putText(cam, "no camera image (model perception)", (20, 180),
                    cv2.FONT_HERSHEY_SIMPLEX, 0.7, (60, 60, 60), 2, cv2.LINE_AA)
    w = 640
    cam = cv2.resize(cam, (w, int(cam.shape[0] * w / cam.shape[1])))
    tree, cmd = m.get("/tree", {}), m.get("/command", {})
    lines = [f"t = {at_s:.1f} s",
             "running: " + " > ".join(tree.get("running", [])[-4:]),
             f"doing: {tree.get('doing', '')}",
             "command: " + ", ".join(f"{k} {cmd.get(k, 0.0):+.2f}"
                                     for k in ("forward", "left", "turn", "roller", "lift")),
             "filtered by: " + (", ".join(cmd.get("filtered_by", [])) or "-"),
             "above: black the true robot, magenta the believed one, rings what it detected"]
    text = np.full((26 * len(lines) + 20, w, 3), 255, np.uint8)
    for i, line in enumerate(lines):
        cv2.putText(text, line[:80], (10, 30 + 26 * i), cv2.FONT_HERSHEY_SIMPLEX, 0.55,
                    (20, 20, 20), 1, cv2.LINE_AA)
    right = np.vstack([cam, text])
    h = max(top.shape[0], right.shape[0])

    def fit(img: np.ndarray) -> np.ndarray:
        return np.vstack([img, np.full((h - img.shape[0], img.shape[1], 3), 255, np.uint8)])
    return np.hstack([fit(top), fit(right)])


def main(argv: list[str] | None = None) -> int:
    """``python -m corral.trees.logs.snapshot``."""
    ap = argparse.ArgumentParser(description="One moment of a run.mcap as a picture.")
    ap.add_argument("mcap", help="a run.mcap written by corral sim or corral run")
    ap.add_argument("--at", type=float, required=True, help="seconds into the run")
    ap.add_argument("--out", required=True, help="the PNG to write")
    args = ap.parse_args(argv)
    path = Path(args.mcap)
    if not path.is_file():
        print(f"snapshot: {path}: no such file", file=sys.stderr)
        return 2
    cv2.imwrite(args.out, picture(path, args.at))
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
