"""corral bench --ray on a local two-node Ray cluster against the process pool.

Starts a Ray head and a second worker node as separate processes (``ray start --head``,
``ray start --address``), one CPU each, runs the same missions through them and through the
process pool (two processes), checks that the runs are identical, and prints the wall time
of each and Ray's overhead per mission: with the connection and the code's upload
(``ray.init``), and without it (the tasks alone).

    python benchmarks/bench_ray.py [--count 40] [--seed 0] [--perception model]
"""

from __future__ import annotations

import argparse
import dataclasses
import io
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from corral.sim.scenario import generate  # noqa: E402
from corral.trees.settings import load_settings  # noqa: E402
from corral.trees.tools.bench import missions  # noqa: E402
from corral.trees.tools.distributed import connected, local_cluster  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=40)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--perception", choices=("model", "render"), default="model")
    args = parser.parse_args()
    settings = load_settings()
    settings = dataclasses.replace(settings, sim=dataclasses.replace(
        settings.sim, perception=args.perception))
    work = [(settings, generate(args.seed + k), None) for k in range(args.count)]

    t0 = time.perf_counter()
    pool = missions(work, 2, None, io.StringIO())
    pool_s = time.perf_counter() - t0

    with tempfile.TemporaryDirectory() as temp, local_cluster(temp) as address:
        t0 = time.perf_counter()
        with connected(address) as ray:
            nodes = sum(n["Alive"] for n in ray.nodes())
            t1 = time.perf_counter()
            on_ray = missions(work, 2, address, io.StringIO())
            t2 = time.perf_counter()
    same = [{k: v for k, v in r.items() if k != "picture"} for r in on_ray] == \
        [{k: v for k, v in r.items() if k != "picture"} for r in pool]
    n = args.count
    print(f"{n} missions ({args.perception} perception, arenas {args.seed}-"
          f"{args.seed + n - 1}); Ray cluster of {nodes} nodes, 1 CPU each")
    print(f"process pool (2 processes): {pool_s:.1f} s, {pool_s / n:.3f} s per mission")
    print(f"Ray, connecting and uploading the code: {t1 - t0:.1f} s")
    print(f"Ray, the tasks: {t2 - t1:.1f} s, {(t2 - t1) / n:.3f} s per mission")
    print(f"overhead per mission against the pool: {((t2 - t0) - pool_s) / n:+.3f} s with the "
          f"connection, {((t2 - t1) - pool_s) / n:+.3f} s without "
          f"({100 * ((t2 - t1) / pool_s - 1):+.1f} %)")
    print(f"runs identical to the pool's: {'yes' if same else 'NO'}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
