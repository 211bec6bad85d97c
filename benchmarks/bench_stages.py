"""Where the seconds went, before and after: two ``corral bench --out`` folders side by side.

Reads each folder's runs.json (the same arenas, run by two versions of the controller or
two configs), prints the seconds per mission in each stage for both and their difference,
the success, the mean time of successes and time ÷ honest bound, and draws the two stacked
bars into one picture.

    corral bench --count 200 --seed S --perception model --out before   # the old code
    corral bench --count 200 --seed S --perception model --out after    # the new code
    python benchmarks/bench_stages.py before after [--out stages-before-after.png]
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from corral.trees.tools.bench_pictures import stage_bars  # noqa: E402
from corral.trees.tools.bench_stats import stage_means  # noqa: E402


def runs_of(folder: Path) -> list[dict]:
    """The optimal planner's runs in a bench folder."""
    return json.loads((folder / "runs.json").read_text())["optimal"]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("before", type=Path)
    parser.add_argument("after", type=Path)
    parser.add_argument("--out", type=Path, default=Path("stages-before-after.png"))
    args = parser.parse_args()
    for folder in (args.before, args.after):
        if not (folder / "runs.json").is_file():
            print(f"bench_stages: {folder / 'runs.json'}: not found (the folder of a "
                  "corral bench --out?)", file=sys.stderr)
            return 2
    before, after = runs_of(args.before), runs_of(args.after)
    if [r["scenario"] for r in before] != [r["scenario"] for r in after]:
        print("bench_stages: the two folders ran different arenas", file=sys.stderr)
        return 2
    means = {"before": stage_means(before), "after": stage_means(after)}
    print(f"{len(before)} arenas ({before[0]['scenario']} to {before[-1]['scenario']})")
    print("| stage | before, s | after, s | change, s |\n|---|---|---|---|")
    for stage in dict.fromkeys([*means["before"], *means["after"]]):
        b, a = means["before"].get(stage, 0.0), means["after"].get(stage, 0.0)
        print(f"| {stage} | {b:.2f} | {a:.2f} | {a - b:+.2f} |")
    for label, runs in (("before", before), ("after", after)):
        ok = [r for r in runs if r["success"]]
        print(f"{label}: success {len(ok)} of {len(runs)} ({100 * len(ok) / len(runs):.1f} %), "
              f"mean time of successes {statistics.fmean(r['time_s'] for r in ok):.2f} s, "
              f"all runs {statistics.fmean(r['time_s'] for r in runs):.2f} s, time ÷ honest "
              f"bound {statistics.fmean(r['time_s'] / r['bound_s'] for r in runs):.3f}")
    stage_bars(means, args.out, "seconds per mission, by stage: before and after")
    print(f"picture: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
