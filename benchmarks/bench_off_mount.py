"""Recordings from a camera off its configured mounting, through `corral perceive` and
`corral calibrate` with the default config.

Renders the perception scenes (tests/synthetic.py) from cameras pitched, rolled and raised
off the configured mounting, up to ±3°, ±2° and ±2 cm, writes each as a .db3 recording,
and prints: balls within 4 m in full view found and missed, detections that are no ball,
the worst position error within 2 m and within 4 m; then what `corral calibrate` fits for
the mounting against the truth.

    python benchmarks/bench_off_mount.py
"""

from __future__ import annotations

import itertools
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from goals import Goals  # noqa: E402

from corral.perception.geometry import project, robot_to_camera  # noqa: E402
from corral.perception.recording import write_db3  # noqa: E402
from corral.trees.settings import load_settings  # noqa: E402
from tests.command import CORRAL  # noqa: E402
from tests.synthetic import SCENES, frames, off_mounting, spec  # noqa: E402

PITCH, ROLL, HEIGHT = (-3.0, -1.5, 0.0, 1.5, 3.0), (-2.0, 0.0, 2.0), (-0.02, 0.0, 0.02)


def score(settings, mount, detections: list[dict]) -> tuple[int, int, int, float, float]:
    """(found, missed, false, worst error within 2 m, worst within 4 m)."""
    cam, r = settings.camera, settings.detector.ball_diameter_m / 2
    found = missed = false = 0
    near = far = 0.0
    for scene, det in zip(SCENES, detections, strict=True):
        truth = scene.truth()
        hidden = max((t for t in truth if t[0] == "blue"), key=lambda t: math.hypot(*t[1])) \
            if scene.inline else None
        for color, p in truth:
            c = robot_to_camera(np.array([[p[0], p[1], r]]), mount)[0]
            (u, v), = project(cam.intrinsics, c[None, :])
            margin = cam.fx * r / c[2]
            whole = c[2] > 0 and margin <= u < cam.width - margin and \
                margin <= v < cam.height - margin
            if not whole or math.hypot(*p) > 4.0 or (color, p) == hidden:
                continue
            err = min((math.dist(p, q) for q in det[color]), default=math.inf)
            if err > 0.2:
                missed += 1
                continue
            found += 1
            if math.hypot(*p) <= 2.0:
                near = max(near, err)
            far = max(far, err)
        for color in ("blue", "red", "green"):
            false += sum(not any(c == color and math.dist(p, q) <= 0.2 for c, p in truth)
                         for q in det[color])
    return found, missed, false, near, far


def main() -> None:
    settings = load_settings()
    totals = [0, 0, 0, 0.0, 0.0]
    worst_fit = [0.0, 0.0, 0.0]
    cases = list(itertools.product(PITCH, ROLL, HEIGHT))
    with tempfile.TemporaryDirectory() as tmp:
        for pitch, roll, height in cases:
            mount = off_mounting(settings, pitch, roll, height)
            path = Path(tmp) / "off.db3"
            write_db3(path, frames(settings, False, mount=mount), spec(settings, False, "bgr8"))
            out = subprocess.run([*CORRAL, "perceive", "--bag",
                                  str(path), "--json"], capture_output=True, text=True,
                                 check=True).stdout
            f, m, fp, near, far = score(settings, mount,
                                        [json.loads(line) for line in out.splitlines()])
            totals = [totals[0] + f, totals[1] + m, totals[2] + fp, max(totals[3], near),
                      max(totals[4], far)]
            overlay = Path(tmp) / "o.yaml"
            subprocess.run([*CORRAL, "calibrate", "--bag", str(path),
                            "--out", str(overlay)], capture_output=True, check=True)
            cam = yaml.safe_load(overlay.read_text())["camera"]
            errs = (abs(cam["pitch_deg"] - 18.0 - pitch), abs(cam["roll_deg"] - roll),
                    abs(cam["mount_height_m"] - 0.30 - height))
            worst_fit = [max(a, b) for a, b in zip(worst_fit, errs, strict=True)]
            print(f"pitch {pitch:+.1f}° roll {roll:+.1f}° height {height * 100:+.0f} cm: "
                  f"found {f}, missed {m}, false {fp}, worst error {near * 100:.1f} cm "
                  f"(≤ 2 m) {far * 100:.1f} cm (≤ 4 m); calibrate off by {errs[0]:.2f}°, "
                  f"{errs[1]:.2f}°, {errs[2] * 100:.2f} cm", flush=True)
    goals = Goals("bench_off_mount")
    print(f"{len(cases)} mountings: found {totals[0]}, missed {totals[1]}, false "
          f"{totals[2]}; worst error {totals[3] * 100:.1f} cm within 2 m (goal 3: "
          f"{goals.check(totals[3] <= 0.03, 'within 2 m ≤ 3 cm')}), "
          f"{totals[4] * 100:.1f} cm within 4 m (goal 6: "
          f"{goals.check(totals[4] <= 0.06, 'within 4 m ≤ 6 cm')}); corral calibrate worst: "
          f"pitch {worst_fit[0]:.2f}°, roll {worst_fit[1]:.2f}° (goal 0.5: "
          f"{goals.check(max(worst_fit[:2]) <= 0.5, 'pitch and roll ≤ 0.5°')}), height "
          f"{worst_fit[2] * 100:.2f} cm (goal 1: "
          f"{goals.check(worst_fit[2] <= 0.01, 'height ≤ 1 cm')})")
    goals.exit()


if __name__ == "__main__":
    main()
