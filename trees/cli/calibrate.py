"""``corral calibrate``: the camera's mounting and colour thresholds fitted to a recording."""

from __future__ import annotations

import argparse
from pathlib import Path

from corral.trees.cli.options import add_config, settings_from


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``corral calibrate``'s options."""
    p = sub.add_parser("calibrate", help="fit the camera's mounting and the colour thresholds "
                                         "to a recording",
                       description="Fits the camera's pitch, roll and height from the "
                                   "floor seen in depth, then finds the balls in a RealSense "
                                   "recording without colour thresholds (round, saturated "
                                   "blobs whose size matches their depth, on the floor), "
                                   "names them by hue, and writes a --config overlay of the "
                                   "mounting, the room's white balance and the detector's "
                                   "colour ranges (checked on the recording: a colour no "
                                   "range fits is refused), a picture of the masks before "
                                   "and after, and the balls detected per frame before and "
                                   "after.")
    p.add_argument("--bag", required=True, metavar="FILE", help="a .bag or .db3 recording")
    p.add_argument("--out", default="calibration.yaml", metavar="FILE",
                   help="the overlay to write (default calibration.yaml); the masks picture "
                        "goes beside it")
    add_config(p)
    p.set_defaults(func=handle)


def handle(args: argparse.Namespace) -> int:
    """Fits the recording; writes the overlay and the masks picture, prints before and after."""
    import cv2

    from corral.perception.calibrate import (
        calibrate,
        counts,
        masks_picture,
        overlay_yaml,
        per_frame,
    )
    from corral.perception.realsense import Recording

    settings = settings_from(args)
    out = Path(args.out)
    rec = Recording(args.bag)
    try:
        cal, frames = calibrate(rec.frames(), settings.detector, settings.camera)
    finally:
        rec.close()
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(overlay_yaml(cal, args.bag))
    before_each = counts(frames, cal.old, settings.camera)
    after_each = counts(frames, cal.new, cal.camera or settings.camera)
    before, after = per_frame(before_each), per_frame(after_each)
    most = max(range(len(frames)), key=lambda i: sum(after_each[i].values()))
    found = frames[most]  # the frame the new thresholds find most in, for the picture
    picture = out.with_name(out.stem + "-masks.png")
    cv2.imwrite(str(picture), masks_picture(found, cal.old, cal.new))
    cam, m = settings.camera, cal.mount
    assert m is not None
    if cal.camera is not None:
        print(f"mounting from the floor in {m.frames} of {m.of} frames: pitch {m.pitch_deg:.2f}° "
              f"(configured {cam.pitch_deg:.2f}°), roll {m.roll_deg:.2f}° "
              f"({cam.roll_deg:.2f}°), height {m.height_m:.3f} m ({cam.mount_height_m:.3f} m)")
    else:
        print(f"mounting not fitted: the floor was seen well enough in {m.frames} of {m.of} frames "
              "(too little floor in the lower image); the configured mounting stays")
    print(f"{cal.frames} frames; balls found without thresholds: " +
          ", ".join(f"{c} {n}" for c, n in cal.balls.items()))
    print(f"{'colour':>6} {'before':>7} {'after':>7}  balls detected per frame")
    for c in before:
        kept = "" if c in cal.fitted else "  (not seen: thresholds unchanged)"
        print(f"{c:>6} {before[c]:>7.2f} {after[c]:>7.2f}{kept}")
    print(f"overlay: {out} (use: --config {out})   masks before/after: {picture}")
    return 0
