"""Does the robot learn its contacts honestly? Whole missions on tuning arenas (model
perception): at each run's end, the roller's learned reliability at the speed it would push
at now, and the floor's learned roll time, each against the world's truth
(``postmortem.contact_honesty``: the truth is the share of 40 balls the run's world takes
in, pushed at that speed as the robot pushes, and the floor's own roll time).

Goal (issue #52): each within its 2σ of the truth in 85-99 % of the runs in ``varied`` (an
honest Gaussian: 95 %; fewer and the σ is too thin, more and it says nothing). Printed
too: success, home short, and the failed runs that believed they held more balls than
they had (the goal: none), and the push's learned speed.

Run: python benchmarks/bench_contacts.py [--count 500] [--seed 10000] [--worlds varied]
"""

from __future__ import annotations

import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from goals import Goals, tuning_missions  # noqa: E402


def main() -> int:
    goals = Goals("bench_contacts")
    for world, seeds, runs in tuning_missions("bench_contacts", __doc__, ["varied"]):
        told = [r["contacts"] for r in runs if r.get("contacts")]
        intake = sum(c["intake_in_2sigma"] for c in told) / len(told)
        roll = sum(c["roll_in_2sigma"] for c in told) / len(told)
        print(f"{len(runs)} {world} missions, seeds {seeds.start}-{seeds.stop - 1}, "
              "model perception")
        met = goals.check(0.85 <= intake <= 0.99, f"{world} intake within 2σ in 85-99 %")
        print(f"  intake reliability within its 2σ of the truth: {100 * intake:.1f} % of runs "
              f"(goal 85-99 %: {met}); learned {statistics.mean(c['intake'] for c in told):.3f}"
              f" ± {statistics.mean(c['intake_sigma'] for c in told):.3f} (mean σ), truth "
              f"{statistics.mean(c['intake_truth'] for c in told):.3f}, at "
              f"{statistics.mean(c['speed_mps'] for c in told):.3f} m/s")
        met = goals.check(0.85 <= roll <= 0.99, f"{world} roll time within 2σ in 85-99 %")
        print(f"  roll time within its 2σ of the truth: {100 * roll:.1f} % of runs (goal "
              f"85-99 %: {met}); learned {statistics.mean(c['roll_time_s'] for c in told):.3f}"
              f" s, truth {statistics.mean(c['roll_time_truth_s'] for c in told):.3f} s")
        failed = [r for r in runs if not r["success"]]
        short = sum(1 for r in failed if r["reason"].startswith("home short"))
        over = sum(1 for r in failed if r.get("believed_held", 0) > r["blue_collected"])
        print(f"  success {len(runs) - len(failed)} of {len(runs)}; home short {short}; "
              f"failed believing they held more than they had: {over}", flush=True)
    goals.exit()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
