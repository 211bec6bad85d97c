"""`corral calibrate-drive --sim` against the simulated drive's truth, and what it buys.

Per arena seed (the chosen world), the simulated robot's drive is drawn
from the seed; its truth is the world's full-scale speeds × the drawn gains, and the
world's response time.

1. The calibration: the fitted forward, sideways and turn speeds against the truth (goal:
   within 3 %), the response time (goal: within 20 %), and the farthest the robot went
   from its start (goal: 0.6 m).
2. With ``--missions``, three whole missions on the same arena and robot:
   - *right*: ``behaviours.drive`` set to the truth;
   - *off*: every axis 20 % off it (× 0.8 on even seeds, × 1.2 on odd ones, the response
     time the other way), uncalibrated;
   - *calibrated*: the calibration run from *off*, its overlay applied.

   Goal: *calibrated* within 1 point of success and 1.5 % of mean time of *right*; the
   mean is also compared on the arenas all three won, where only the drive differs.

    python benchmarks/bench_drive.py --seed 0 --count 20
    python benchmarks/bench_drive.py --seed 0 --count 100 --missions
"""

from __future__ import annotations

import argparse
import dataclasses
import multiprocessing
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from goals import Goals  # noqa: E402


def scaled(drive, factor: float):  # noqa: ANN001, ANN201
    """``drive`` with every speed × ``factor`` and the response time ÷ it."""
    return dataclasses.replace(drive, forward_full_mps=drive.forward_full_mps * factor,
                               lateral_full_mps=drive.lateral_full_mps * factor,
                               turn_full_deg_s=drive.turn_full_deg_s * factor,
                               response_time_s=drive.response_time_s / factor)


def with_drive(settings, drive):  # noqa: ANN001, ANN201
    return dataclasses.replace(settings, behaviours=dataclasses.replace(
        settings.behaviours, drive=drive))


def run(job: tuple[int, str, bool, str]) -> dict:
    from corral.sim.scenario import generate
    from corral.trees.run.simulate import simulate
    from corral.trees.settings import load_settings
    from corral.trees.tools.calibrate_drive import CalibrateDriveError, run_in_sim, sim_truth
    seed, world, missions, perception = job
    base = load_settings()
    base = dataclasses.replace(base, sim=dataclasses.replace(base.sim, world=world,
                                                             perception=perception))
    model = dataclasses.replace(base, sim=dataclasses.replace(base.sim, perception="model"))
    factor = 0.8 if seed % 2 == 0 else 1.2
    arena = generate(seed)
    truth = sim_truth(base, arena)
    off = scaled(truth, factor)
    # goal 1 as a user runs it (from the default drive); goal 2 from the drive 20 % off
    try:
        test = run_in_sim(with_drive(base, off) if missions else base, seed)
    except CalibrateDriveError as exc:
        return {"seed": seed, "failed": str(exc)}
    fit = test.fit
    measured = dataclasses.replace(truth, forward_full_mps=fit.forward.speed,
                                   lateral_full_mps=fit.left.speed,
                                   turn_full_deg_s=fit.turn.speed,
                                   response_time_s=fit.response_time_s)
    out = {"seed": seed, "factor": factor,
           "errors": [fit.forward.speed / truth.forward_full_mps - 1,
                      fit.left.speed / truth.lateral_full_mps - 1,
                      fit.turn.speed / truth.turn_full_deg_s - 1,
                      fit.response_time_s / truth.response_time_s - 1],
           "farthest_m": test.true_farthest_m, "skipped": len(fit.skipped)}
    if missions:
        for name, drive in (("right", truth), ("off", off), ("calibrated", measured)):
            summary = simulate(with_drive(model, drive), arena).summary
            out[name] = (summary["success"], summary["time_s"])
    return out


def main() -> int:
    from corral.trees.cli.options import WORLDS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0, help="first arena seed (default 0)")
    parser.add_argument("--count", type=int, default=20, help="arenas (default 20)")
    parser.add_argument("--world", default="realistic", choices=WORLDS)
    parser.add_argument("--missions", action="store_true",
                        help="also run the three missions per arena (goal 2)")
    parser.add_argument("--perception", default="render", choices=("render", "model"),
                        help="how the calibration sees (default render: rendered frames "
                             "through the detector, as corral calibrate-drive --sim does); "
                             "the missions always use the model")
    parser.add_argument("--jobs", type=int, default=multiprocessing.cpu_count())
    args = parser.parse_args()
    jobs = [(s, args.world, args.missions, args.perception)
            for s in range(args.seed, args.seed + args.count)]
    with multiprocessing.get_context("fork").Pool(args.jobs) as pool:
        every = pool.map(run, jobs)
    goals = Goals("bench_drive")
    rows = [r for r in every if "failed" not in r]
    goals.check(len(rows) == len(every), "every arena calibrated")
    for r in every:
        if "failed" in r:
            print(f"arena {r['seed']}: {r['failed']}")
    start = "a drive 20 % off the truth" if args.missions else "the default drive"
    print(f"arenas {args.seed}-{args.seed + args.count - 1}, {args.world} world, calibration "
          f"with {args.perception} perception from {start}")
    for k, (name, goal) in enumerate((("forward", 0.03), ("sideways", 0.03), ("turn", 0.03),
                                      ("response time", 0.20))):
        errs = [abs(r["errors"][k]) for r in rows]
        within = sum(e <= goal for e in errs)
        print(f"{name:14s} |error| median {100 * statistics.median(errs):5.2f} %, max "
              f"{100 * max(errs):5.2f} %; within {100 * goal:.0f} %: {within} of {len(rows)} "
              f"({goals.check(within == len(rows), f'{name} within {100 * goal:.0f} %')})")
    far = max(r["farthest_m"] for r in rows)
    print(f"farthest the body went from its start (the world's truth): {far:.2f} m "
          f"(goal ≤ 0.6 m: {goals.check(far <= 0.6, 'farthest ≤ 0.6 m')})")
    print(f"moves not measured: {sum(r['skipped'] for r in rows)} of {12 * len(rows)}")
    if args.missions:
        for name in ("right", "off", "calibrated"):
            wins = [r[name] for r in rows]
            ok = [t for s, t in wins if s]
            print(f"missions, drive {name:10s}: {sum(s for s, _ in wins)} of {len(wins)} "
                  f"({100 * len(ok) / len(wins):.1f} %), mean time of successes "
                  f"{statistics.fmean(ok):.2f} s")
        right = [t for s, t in (r["right"] for r in rows) if s]
        cal = [t for s, t in (r["calibrated"] for r in rows) if s]
        gap = 100 * (sum(r["calibrated"][0] for r in rows) - sum(r["right"][0] for r in rows)) \
            / len(rows)
        slower = 100 * (statistics.fmean(cal) / statistics.fmean(right) - 1)
        print(f"calibrated against right: success {gap:+.1f} points (goal within 1: "
              f"{goals.check(abs(gap) <= 1, 'success within 1 point')}), mean time "
              f"{slower:+.1f} % (goal within 1.5 %: "
              f"{goals.check(abs(slower) <= 1.5, 'time within 1.5 %')})")
        # Means over different sets of successes differ by which hard arenas each one won:
        # the same arenas, all three won, compare the drives alone.
        both = [r for r in rows if all(r[name][0] for name in ("right", "off", "calibrated"))]
        paired = {name: statistics.fmean(r[name][1] for r in both)
                  for name in ("right", "off", "calibrated")}
        print(f"on the {len(both)} arenas all three won: right {paired['right']:.2f} s, off "
              f"{paired['off']:.2f} s ({100 * (paired['off'] / paired['right'] - 1):+.1f} %), "
              f"calibrated {paired['calibrated']:.2f} s "
              f"({100 * (paired['calibrated'] / paired['right'] - 1):+.1f} %)")
        worst = sorted(both, key=lambda r: abs(r["calibrated"][1] - r["right"][1]))[-3:]
        print("largest calibrated - right differences: " + ", ".join(
            f"arena {r['seed']} {r['calibrated'][1] - r['right'][1]:+.1f} s" for r in worst))
    goals.exit()
    return 0


if __name__ == "__main__":
    sys.exit(main())
