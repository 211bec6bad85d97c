"""Does ``corral replay`` give every command again to the bit, on rendered and modelled runs?

Runs missions with logs (half rendered through the detector, half with the perception
model; realistic, harsh and varied worlds in turn), replays each from its run.mcap with the
settings it had, and counts the ticks whose command is the logged one exactly; then replays
each under another config and reports where the first difference came.

Goal (issue #31): on 20 simulated logs, render and model, with the same config, 100 % of
ticks give identical commands.

Arenas 600-619 (tuning arenas: nothing is tuned here).

Run: python benchmarks/bench_replay.py [--logs 20] [--jobs 2]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from corral.sim.scenario import generate  # noqa: E402
from corral.trees.logs.reader import read_run  # noqa: E402
from corral.trees.settings import load_settings  # noqa: E402
from corral.trees.tools.bench import missions  # noqa: E402
from corral.trees.tools.replay import replay  # noqa: E402

WORLDS = ("realistic", "harsh", "varied")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--logs", type=int, default=20)
    ap.add_argument("--jobs", type=int, default=2)
    args = ap.parse_args()
    base = load_settings()
    other = load_settings(None, {"behaviours": {"route": {"speed": 0.7}}}, "route.speed 0.7")
    work = []
    for k in range(args.logs):
        perception = "render" if k % 2 == 0 else "model"
        sim = dataclasses.replace(base.sim, perception=perception,
                                  world=WORLDS[k % len(WORLDS)])
        work.append((dataclasses.replace(base, sim=sim), generate(600 + k)))
    total = same = 0
    with tempfile.TemporaryDirectory() as tmp:
        missions([(s, a, f"{tmp}/{k}") for k, (s, a) in enumerate(work)], args.jobs,
                 stream=open("/dev/null", "w"))  # noqa: SIM115
        print(f"{'log':34} {'ticks':>6} {'same':>6}  replay s  under route.speed 0.7")
        for k, (s, a) in enumerate(work):
            data = read_run(Path(f"{tmp}/{k}"))
            started = time.perf_counter()
            result = replay(data, data.settings())
            took = time.perf_counter() - started
            moved = replay(data, other)
            first = f"first differs at {moved.first.t:.2f} s" if moved.first else "never differs"
            total, same = total + result.ticks, same + result.same
            name = f"{a.name} {s.sim.perception} {s.sim.world}"
            print(f"{name:34} {result.ticks:6d} {result.same:6d}  {took:8.2f}  {first}")
    print(f"\n{args.logs} logs, {total} ticks: {same} commands identical to the bit "
          f"({100.0 * same / total:.2f} %; goal 100 %)")
    return 0 if same == total else 1


if __name__ == "__main__":
    sys.exit(main())
