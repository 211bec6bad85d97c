"""Round, not flat: out to which range the depth tells a ball from a flat disc of its size.

Renders a ball and, apart, a ball-sized paper disc on the floor and a ball-sized patch
standing upright at a ball's height, facing the camera (the case only depth can tell), at
ranges from 0.7 to 4.3 m and at several bearings, with the sim's depth noise, and prints
per range bin the quantiles of the two cues the detector uses: the depth's bulge (measured
over a sphere's: about 1 for a ball, about 0 for a flat thing) and the blob's fill of the
sphere's ellipse. The bulge holds out to the range where the balls' 2nd percentile stays
above ``detector.bulge_min`` and the patches' 98th below it.

    python benchmarks/bench_round.py
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from corral.perception.detector import Detector  # noqa: E402
from corral.perception.frame import Frame  # noqa: E402
from corral.sim.render import FlatPatch, SceneBall  # noqa: E402
from corral.trees.settings import load_settings  # noqa: E402
from tests.synthetic import renderers  # noqa: E402


def cues(det: Detector, frame: Frame) -> list[tuple[float, float, float | None]]:
    """(range, fill share of the sphere's ellipse, bulge) of every blue blob in the frame."""
    out = []
    for b, _, _ in det.mask_blobs(det.masks(frame.color)["blue"]):
        located = det.locate(frame, b.u, b.v, b.radius)
        if located is None:
            continue
        centre = located[0]
        dist = float(np.linalg.norm(centre))
        out.append((dist, b.fill * dist / float(centre[2]),
                    det.bulge(frame, b.u, b.v, b.radius, centre)))
    return out


def main() -> None:
    settings = load_settings()
    cam, d = settings.camera, settings.detector
    render, _ = renderers(settings, seed=5)
    rng = np.random.default_rng(5)
    rows: dict[str, dict[float, list[tuple[float, float | None]]]] = {
        "ball": {}, "disc": {}, "patch": {}}
    for rx in np.arange(0.7, 4.3, 0.1):
        for bearing in (-0.35, -0.15, 0.0, 0.2, 0.4):
            x, y = 0.45 + rx, rx * math.tan(bearing)
            for kind in rows:
                balls = (SceneBall(x, y, "blue"),) if kind == "ball" else ()
                flats = {"ball": (), "disc": (FlatPatch(
                    (x, y, 0.0005), (0, 0, 1), (1, 0, 0), 0.036, 0.036, "blue"),),
                    "patch": (FlatPatch((x, y, 0.036), (-math.cos(bearing), -math.sin(bearing),
                                                        0), (-math.sin(bearing),
                                                             math.cos(bearing), 0),
                                        0.036, 0.036, "blue"),)}[kind]
                bgr, depth = render.render((0.45, 0.0, 0.0), balls, rng, flats=flats)
                frame = Frame(bgr, depth, cam.intrinsics, cam.depth_scale_m, 0.0, 0)
                for dist, fill, bulge in cues(Detector(d, cam), frame):
                    rows[kind].setdefault(round(dist * 2) / 2, []).append((fill, bulge))
    print(f"bulge_min {d.bulge_min}, min_fill {d.min_fill}, bulge_max_range_m "
          f"{d.bulge_max_range_m}")
    print(f"{'range m':>7} | {'ball bulge p2/p50':>17} {'fill p2':>7} | "
          f"{'disc fill p98':>13} | {'patch bulge p50/p98':>19} | n ball/disc/patch")
    holds, broken = 0.0, False

    def q(v: list, p: float) -> float:
        return float(np.percentile(v, p)) if v else math.nan
    for r in sorted(set().union(*rows.values())):
        ball, disc, patch = (rows[k].get(r, []) for k in ("ball", "disc", "patch"))
        bb = [b for _, b in ball if b is not None]
        pb = [b for _, b in patch if b is not None]
        print(f"{r:>7.1f} | {q(bb, 2):>8.2f}/{q(bb, 50):<8.2f} "
              f"{q([f for f, _ in ball], 2):>7.2f} | {q([f for f, _ in disc], 98):>13.2f} | "
              f"{q(pb, 50):>9.2f}/{q(pb, 98):<9.2f} | {len(ball)}/{len(disc)}/{len(patch)}")
        ok = bool(bb) and q(bb, 2) > d.bulge_min and (not pb or q(pb, 98) < d.bulge_min)
        broken = broken or not ok
        holds = r if not broken else holds
    print(f"the depth's bulge tells a ball from a flat patch out to about {holds:.1f} m "
          "(bins of 0.5 m, the sim's depth noise 0.001 × range² per pixel); floor discs "
          "are told by their fill at every range")


if __name__ == "__main__":
    main()
