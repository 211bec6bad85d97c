"""Is corral fit-world worth having: fitted from 10 missions' logs, does it predict a bench?

For each of three worlds that are none of the named ones (benchmarks/worlds/fit-*.yaml,
never shown to the fit): run 10 missions there with logs, strip every channel only the
simulator writes, fit a world from what is left (``corral fit-world``, base realistic),
and compare the fitted values with the true ones; then bench the same arenas under the
fitted world and under the true one.

Goals (issues #31, #51):
- camera latency's mean within 10 ms; frame drop within 0.02; misses within 0.03; false
  blobs within 0.1 a frame; each drive gain within 5 % of the mean of the gains the logged
  runs truly had (each run draws its own in a world with a gain spread), and the spread
  within 0.08; the wheels' response within 0.03 s; the mounting's pitch within 0.5°;
- 10 logs fitted in ≤ 60 s on 2 cores;
- a bench of 200 arenas under the fitted world: success within 3 points and mean time
  within 5 % of the same bench under the true world.

The logged missions use arenas 900-909 and the benches arenas 500-699 (tuning arenas: the
fit, not the controller, is what is measured; neither was tuned on them).

Run: python benchmarks/bench_fit_world.py [--count 200] [--jobs 2] [--perception model]
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from corral.sim.faults import Faults  # noqa: E402
from corral.sim.scenario import generate  # noqa: E402
from corral.trees.cli.options import world_overlay  # noqa: E402
from corral.trees.logs.reader import read_run, without_sim_only  # noqa: E402
from corral.trees.settings import load_settings  # noqa: E402
from corral.trees.tools.bench import missions  # noqa: E402
from corral.trees.tools.bench_stats import stats  # noqa: E402
from corral.trees.tools.fit_world import fit_world  # noqa: E402

WORLDS = Path(__file__).resolve().parent / "worlds"
GOALS = {  # key: (what is compared, tolerance, relative?)
    "camera latency mean (s)": 0.010, "frame_drop": 0.02, "miss": 0.03, "false_blobs": 0.1,
    "gain_forward": 0.05, "gain_lateral": 0.05, "gain_turn": 0.05,
    "gain_spread": 0.08, "response (s)": 0.03, "mount pitch (deg)": 0.5}


RELATIVE = ("gain_forward", "gain_lateral", "gain_turn")  # errors as a fraction of the truth


def in_world(path: Path, perception: str):
    """The settings with the world file's world, and that world's profile."""
    _, overlay = world_overlay(str(path))  # checked as --world checks it
    settings = load_settings(None, overlay, path)
    settings = dataclasses.replace(settings, sim=dataclasses.replace(
        settings.sim, perception=perception))
    return settings, settings.sim.worlds.fitted


def compared(fit, truth, sim, seeds) -> dict[str, tuple[float, float, float]]:
    """(fitted, true, error) for each goal's quantity; gains' errors are relative.

    The true gains are the mean of those the simulator drew for the logged runs (``seeds``).
    """
    e = fit.estimates
    rows = {"camera latency mean (s)": (e["camera_latency_mean_s"].value,
                                        (truth.camera_latency_min_s + truth.camera_latency_max_s)
                                        / 2),
            "frame_drop": (e["frame_drop"].value, truth.frame_drop),
            "miss": (e["miss"].value, truth.miss),
            "false_blobs": (e["false_blobs"].value, truth.false_blobs),
            "mount pitch (deg)": (e["mount_pitch_offset_deg"].value,
                                  truth.mount_pitch_offset_deg)}
    drawn = np.mean([Faults(truth, s, (5.0, 3.0), sim.wall_height_m).gains for s in seeds],
                    axis=0)
    for axis, true_gain in zip(("forward", "lateral", "turn"), drawn, strict=True):
        rows[f"gain_{axis}"] = (e[f"gain_{axis}"].value, float(true_gain))
    rows["gain_spread"] = (e["gain_spread"].value, truth.gain_spread)
    rows["response (s)"] = (e["response_time_s"].value, sim.response_s(truth))
    return {k: (f, t, abs(f - t) / t if k in RELATIVE else abs(f - t))
            for k, (f, t) in rows.items()}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=200, help="bench arenas (default 200)")
    ap.add_argument("--logs", type=int, default=10, help="missions to fit from (default 10)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--perception", default="model", choices=("model", "render"))
    ap.add_argument("--worlds", nargs="*", default=["fit-a", "fit-b", "fit-c", "fit-d"])
    args = ap.parse_args()
    all_met = True
    for name in args.worlds:
        settings, truth = in_world(WORLDS / f"{name}.yaml", args.perception)
        with tempfile.TemporaryDirectory() as tmp:
            work = [(settings, generate(900 + k), f"{tmp}/{k}") for k in range(args.logs)]
            missions(work, args.jobs, stream=open("/dev/null", "w"))  # noqa: SIM115
            for k in range(args.logs):
                without_sim_only(Path(f"{tmp}/{k}/run.mcap"), Path(f"{tmp}/{k}/robot.mcap"))
            started = time.perf_counter()
            runs = [read_run(Path(f"{tmp}/{k}/robot.mcap")) for k in range(args.logs)]
            fit = fit_world(runs, load_settings().sim.worlds.realistic)
            fit_s = time.perf_counter() - started
        fast = fit_s <= 60.0 * args.logs / 10
        all_met &= fast
        print(f"\n## {name} ({args.perception}): fitted from {args.logs} logs in {fit_s:.1f} s "
              f"(goal ≤ 60 s for 10: {'yes' if fast else 'NO'})")
        print(f"{'quantity':26} {'fitted':>9} {'true':>9} {'error':>9} {'goal':>7}  met")
        for key, (f, t, err) in compared(fit, truth, settings.sim,
                                         [900 + k for k in range(args.logs)]).items():
            met = err <= GOALS[key]
            all_met &= met
            unit = " (rel)" if key in RELATIVE else ""
            print(f"{key:26} {f:9.4f} {t:9.4f} {err:9.4f} {GOALS[key]:7.3f}  "
                  f"{'yes' if met else 'NO'}{unit}")
        fitted = dataclasses.replace(settings, sim=dataclasses.replace(
            settings.sim, worlds=dataclasses.replace(settings.sim.worlds, fitted=fit.profile)))
        arenas = [generate(500 + k) for k in range(args.count)]
        got = {}
        for which, s in (("true", settings), ("fitted", fitted)):
            runs_ = missions([(s, a, None) for a in arenas], args.jobs,
                             stream=open("/dev/null", "w"))  # noqa: SIM115
            got[which] = stats(runs_)
        t_true, t_fit = got["true"]["mean_success_s"], got["fitted"]["mean_success_s"]
        d_success = 100 * (got["fitted"]["success_rate"] - got["true"]["success_rate"])
        d_time = t_fit / t_true - 1
        print(f"bench of {args.count} arenas (500-{499 + args.count}): true world "
              f"{100 * got['true']['success_rate']:.1f} % at {t_true:.2f} s a success; fitted "
              f"{100 * got['fitted']['success_rate']:.1f} % in {t_fit:.2f} s: success "
              f"{d_success:+.1f} points (goal within 3), mean time {100 * d_time:+.1f} % "
              f"(goal within 5 %)")
        all_met &= abs(d_success) <= 3 and abs(d_time) <= 0.05
    print(f"\nevery goal met: {'yes' if all_met else 'no'}")
    return 0 if all_met else 1


if __name__ == "__main__":
    sys.exit(main())
