"""Does measuring the roller first help the mission? Paired whole missions on tuning arenas
(model perception): each arena's robot as it comes (its roller unmeasured: the family
prior), and the same robot after ``corral calibrate-intake --sim`` on it (the drive measured
first, as the bring-up does; then 4 pushes a band, counted by the camera).

Printed: success and mean time of successes each way, the runs that flipped each way, the
push's speed at the mission's start each way (the fastest band the prior trusts), the
calibration's agreement with the world's own account of its pushes, and its simulated
length. No goal of its own: the issue (#52) asks for the measurement on the robot, and this
says what it is worth here.

Run: python benchmarks/bench_calibrated_intake.py [--count 60] [--seed 10000] [--world harsh]
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys

from corral.behaviours.algorithms.intake import push_speed_mps
from corral.sim.scenario import generate, is_tuning_seed
from corral.trees.run.simulate import simulate
from corral.trees.settings import Settings, load_settings
from corral.trees.tools.calibrate_drive import CalibrateDriveError
from corral.trees.tools.calibrate_intake import run_in_sim


def calibrated(settings: Settings, seed: int) -> tuple[Settings, int, int, float]:
    """``settings`` with arena ``seed``'s roller measured; the counts agreeing, counted, sim s."""
    try:
        test = run_in_sim(settings, seed)
    except CalibrateDriveError as exc:  # the drive's fit refused: the roller measured anyway
        print(f"{seed}: {exc}; the roller measured with the drive as configured")
        test = run_in_sim(settings, seed, drive_first=False)
    counted = [(p.outcome, t) for p, t in zip(test.pushes, test.truth or (), strict=True)
               if p.outcome != "unclear"]
    out = dataclasses.replace(settings, behaviours=dataclasses.replace(settings.behaviours,
                                                                       intake=test.intake))
    return out, sum(o == t for o, t in counted), len(counted), test.sim_time_s


def start_speed(settings: Settings) -> float:
    """The push's meeting speed before any push of the mission, m/s."""
    from corral.behaviours.algorithms.intake import Contacts, IntakeBelief
    s = settings.behaviours
    learned = Contacts(IntakeBelief.prior(s.intake), 0.5, 0.3)
    return push_speed_mps(learned, s.intake.want, s.track.push_speed * s.drive.forward_full_mps)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=60)
    ap.add_argument("--seed", type=int, default=10000)
    ap.add_argument("--world", default="harsh")
    args = ap.parse_args()
    seeds = range(args.seed, args.seed + args.count)
    if not all(is_tuning_seed(s) for s in seeds):
        sys.exit(f"bench_calibrated_intake: seeds {seeds.start}-{seeds.stop - 1} are not all "
                 "tuning arenas (0-999, 10000-19999)")
    base = load_settings(extra={"sim": {"world": args.world, "perception": "model"}})
    rows, agree, counted, lengths, speeds = [], 0, 0, [], []
    for seed in seeds:
        mine, a, c, length = calibrated(base, seed)
        agree, counted = agree + a, counted + c
        lengths.append(length)
        speeds.append((start_speed(base), start_speed(mine)))
        pair = [simulate(s, generate(seed), link="local").summary for s in (base, mine)]
        rows.append(pair)
        print(f"{seed}: unmeasured {'ok' if pair[0]['success'] else 'FAIL'} "
              f"{pair[0]['time_s']:.1f} s, measured {'ok' if pair[1]['success'] else 'FAIL'} "
              f"{pair[1]['time_s']:.1f} s", flush=True)
    n = len(rows)
    for k, label in ((0, "roller unmeasured (the family prior)"),
                     (1, "roller measured by calibrate-intake")):
        ok = [r[k] for r in rows if r[k]["success"]]
        print(f"{label}: success {len(ok)} of {n} ({100 * len(ok) / n:.1f} %), mean time "
              f"{statistics.mean(r['time_s'] for r in ok):.2f} s, first push at "
              f"{statistics.mean(s[k] for s in speeds):.3f} m/s (mean)")
    fixed = sum(1 for a, b in rows if b["success"] and not a["success"])
    broken = sum(1 for a, b in rows if a["success"] and not b["success"])
    print(f"paired, {args.world}, seeds {seeds.start}-{seeds.stop - 1}: {fixed} fixed, "
          f"{broken} broken by measuring the roller first")
    print(f"calibrate-intake agreed with the world on {agree} of {counted} pushes counted; "
          f"{statistics.mean(lengths):.0f} s simulated each (mean)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
