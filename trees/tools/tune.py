"""``corral tune``: an Optuna search over config keys, on tuning arenas only.

A search space is a YAML file that names config keys (dotted, as in config/default.yaml)
and their ranges::

    behaviours.track.far_m: {low: 0.6, high: 1.6}          # a float in [low, high]
    behaviours.progress.max_recoveries: {low: 1, high: 4, int: true}
    behaviours.rotate.speed: {low: 0.5, high: 1.0, step: 0.05}
    behaviours.safety.max_latency_s: {low: 0.1, high: 1.0, log: true}
    behaviours.rotate.translate: {choices: [none, home]}

Each trial draws values (TPE), runs its missions in chunks (on Ray or in the process pool)
and reports the objective after each chunk, so that a trial clearly worse than the median
so far is pruned before it has run all its arenas. The study lives in an Optuna storage (a
SQLite file by default, or any URL Optuna takes), so several machines can share it and a
stopped study resumes. At the end: the best trial's overlay (``best.yaml``, a ``--config``
file), ``report.md`` (its figures, the parameters' importances) and ``history.png``; with
``--evaluate SEED``, the defaults and the overlay on the same 200 arenas, once.
"""

from __future__ import annotations

import dataclasses
import io
import math
import statistics
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import cv2
import numpy as np
import yaml

from corral.config import merged, read_yaml
from corral.sim.scenario import TUNING_BLOCKS, Scenario, generate
from corral.trees.settings import Settings, SettingsError, load_settings
from corral.trees.tools.bench import missions
from corral.trees.tools.bench_stats import stats, table


@dataclasses.dataclass(frozen=True)
class Param:
    """One config key of the search space and how it is drawn."""

    key: str  # dotted config key
    low: float | None = None
    high: float | None = None
    step: float | None = None
    log: bool = False
    integer: bool = False
    choices: tuple[Any, ...] | None = None

    def suggest(self, trial: Any) -> Any:
        """This parameter's value for ``trial`` (an optuna.Trial)."""
        if self.choices is not None:
            return trial.suggest_categorical(self.key, list(self.choices))
        low, high = self.bounds()
        if self.integer:
            return trial.suggest_int(self.key, int(low), int(high), step=int(self.step or 1),
                                     log=self.log)
        return trial.suggest_float(self.key, low, high, step=self.step, log=self.log)

    def bounds(self) -> tuple[float, float]:
        """``low`` and ``high`` of a numeric parameter (the loader has checked both are set)."""
        if self.low is None or self.high is None:
            raise ValueError(f"{self.key}: a numeric parameter needs low and high")
        return self.low, self.high

    def corners(self) -> list[Any]:
        """The values at the space's edges, checked against the config before a search."""
        if self.choices is not None:
            return list(self.choices)
        low, high = self.bounds()
        return [int(low), int(high)] if self.integer else [low, high]


def _param(path: Path, key: str, spec: Any) -> Param:
    """One entry of a search-space file, or a one-line SettingsError naming it."""
    where = f"{path}: {key}"
    if not isinstance(spec, dict):
        raise SettingsError(f"{where}: expected {{low: …, high: …}} or {{choices: […]}}, "
                            f"got {spec!r}")
    unknown = set(spec) - {"low", "high", "step", "log", "int", "choices"}
    if unknown:
        raise SettingsError(f"{where}: unknown field {sorted(unknown)[0]!r} (expected low, "
                            "high, step, log, int or choices)")
    if "choices" in spec:
        choices = spec["choices"]
        if not isinstance(choices, list) or not choices or set(spec) != {"choices"}:
            raise SettingsError(f"{where}: choices must be a non-empty list, alone")
        return Param(key, choices=tuple(choices))
    try:
        low, high = float(spec["low"]), float(spec["high"])
    except (KeyError, TypeError, ValueError):
        raise SettingsError(f"{where}: expected numbers low and high, got {spec!r}") from None
    if not low < high:
        raise SettingsError(f"{where}: low ({low:g}) must be below high ({high:g})")
    if spec.get("log") and low <= 0:
        raise SettingsError(f"{where}: a log range needs low > 0, got {low:g}")
    step = spec.get("step")
    if step is not None and (not isinstance(step, int | float) or step <= 0):
        raise SettingsError(f"{where}: step must be a positive number, got {step!r}")
    return Param(key, low, high, step, bool(spec.get("log", False)), bool(spec.get("int")))


def overlay(values: dict[str, Any]) -> dict[str, Any]:
    """Dotted keys and their values as a nested mapping: the shape of a --config file."""
    out: dict[str, Any] = {}
    for key, value in values.items():
        node = out
        *parents, leaf = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    return out


def load_space(path: Path, config: str | None) -> list[Param]:
    """The search space in ``path``; every key and every edge of its range checked."""
    data = read_yaml(path, SettingsError)
    if not isinstance(data, dict) or not data:
        raise SettingsError(f"{path}: expected a mapping of config keys to ranges")
    space = [_param(path, str(key), spec) for key, spec in data.items()]
    for p in space:
        for value in p.corners():  # a key the config does not have, or a value it refuses
            load_settings(config, overlay({p.key: value}), f"{path} ({p.key}: {value!r})")
    return space


def tuning_arenas(seed: int, count: int) -> list[Scenario]:
    """``count`` arenas from ``seed``, all tuning seeds; evaluation seeds are refused."""
    if count < 1:
        raise SettingsError("tune: --count takes a whole number of at least 1")
    if not any(seed in block and seed + count <= block.stop for block in TUNING_BLOCKS):
        raise SettingsError(f"tune: arenas {seed}-{seed + count - 1} are not all tuning "
                            "arenas: tune on seeds 0-999 or 10000-19999 (evaluation blocks "
                            "1000-1999 and 4000-5999 are for figures only)")
    return [generate(seed + k) for k in range(count)]


def score(runs: Sequence[dict[str, Any]], objective: str, floor: float,
          time_limit_s: float) -> float:
    """The trial's value, lower is better, over the runs it has so far.

    ``mean_time``: the mean time, a failed run counted at the time limit;
    ``mean_success_time``: the mean time of the successes. Either way, a success rate
    below ``floor`` is a failure: the time limit, times 1 + the shortfall, worse than any
    run that meets it.
    """
    ok = [r for r in runs if r["success"]]
    rate = len(ok) / len(runs)
    if rate < floor or not ok:
        return time_limit_s * (1.0 + floor - rate)
    if objective == "mean_success_time":
        return statistics.fmean(r["time_s"] for r in ok)
    return statistics.fmean(r["time_s"] if r["success"] else time_limit_s for r in runs)


@dataclasses.dataclass
class Study:
    """What a search needs: the space, the arenas, how to run and how to score."""

    space: list[Param]
    arenas: list[Scenario]
    config: str | None
    base: dict[str, Any]  # the --config overlay (and the command line's), as a mapping
    objective: str = "mean_time"
    floor: float = 0.95
    chunks: int = 4
    jobs: int = 2
    ray: str | None = None

    def settings(self, values: dict[str, Any]) -> Settings:
        """The settings of a trial: the config, the command line, then its values."""
        return load_settings(self.config, merged(self.base, overlay(values)), "trial")

    def run(self, settings: Settings, arenas: Sequence[Scenario]) -> list[dict[str, Any]]:
        """The missions of ``arenas`` under ``settings``."""
        return missions([(settings, a, None) for a in arenas], self.jobs, self.ray,
                        io.StringIO())  # the trials report, not each mission

    def objective_of(self, trial: Any) -> float:
        """One trial: its missions chunk by chunk, reported, pruned when clearly worse."""
        import optuna
        settings = self.settings({p.key: p.suggest(trial) for p in self.space})
        runs: list[dict[str, Any]] = []
        size = math.ceil(len(self.arenas) / max(1, self.chunks))
        for step, k in enumerate(range(0, len(self.arenas), size)):
            runs += self.run(settings, self.arenas[k:k + size])
            value = score(runs, self.objective, self.floor, settings.sim.time_limit_s)
            trial.report(value, step)
            if len(runs) < len(self.arenas) and trial.should_prune():
                trial.set_user_attr("runs", len(runs))
                raise optuna.TrialPruned(f"after {len(runs)} arenas: {value:.2f}")
        s = stats(runs)
        for name in ("success_rate", "mean_s", "mean_success_s", "mean_over_bound"):
            trial.set_user_attr(name, s[name])
        trial.set_user_attr("runs", len(runs))
        return value


def search(study_def: Study, trials: int, storage: str, name: str, seed: int,
           on_trial: Callable[[Any], None] | None = None) -> Any:
    """Runs the study until it holds ``trials`` finished trials; returns the optuna study."""
    import optuna
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    try:
        study = optuna.create_study(
            study_name=name, storage=storage, load_if_exists=True, direction="minimize",
            sampler=optuna.samplers.TPESampler(seed=seed),
            pruner=optuna.pruners.MedianPruner(n_startup_trials=5, n_warmup_steps=0))
    except Exception as exc:  # noqa: BLE001 - whatever the storage's driver raises on a bad URL
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise SettingsError(f"--storage {storage}: cannot open the study there: "
                            f"{first}") from None
    finished = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.PRUNED)

    def left() -> int:
        return trials - len(study.get_trials(deepcopy=False, states=finished))
    while left() > 0:
        study.optimize(study_def.objective_of, n_trials=1, catch=())
        if on_trial is not None:
            on_trial(study.trials[-1])
    return study


def history_picture(study: Any, path: Path) -> None:
    """The optimisation history: each trial's value (pruned ones grey), the best so far."""
    import optuna
    done = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    pruned = [t for t in study.trials if t.state == optuna.trial.TrialState.PRUNED]
    w, h, m = 900, 420, 60
    img = np.full((h, w, 3), 255, np.uint8)
    font = cv2.FONT_HERSHEY_SIMPLEX
    values = [t.value for t in done] + [t.intermediate_values[max(t.intermediate_values)]
                                        for t in pruned if t.intermediate_values]
    if not values:
        cv2.imwrite(str(path), img)
        return
    lo = min(values)  # failures (far above) sit on the top edge, so the rest can be read
    hi = min(max(values), lo + 2.0 * (statistics.median(values) - lo) + 1.0)
    hi = max(hi, lo + 1.0)  # one trial, or all alike: a scale of a second still
    n = max(1, len(study.trials) - 1)

    def at(number: int, value: float) -> tuple[int, int]:
        return (int(m + (w - 2 * m) * number / n),
                int(h - m - (h - 2 * m) * (min(value, hi) - lo) / (hi - lo)))
    for t in pruned:
        if t.intermediate_values:
            cv2.circle(img, at(t.number, t.intermediate_values[max(t.intermediate_values)]), 4,
                       (170, 170, 170), -1)
    best, line = math.inf, []
    for t in sorted(done, key=lambda t: t.number):
        cv2.circle(img, at(t.number, t.value), 5, (200, 120, 30), -1)
        best = min(best, t.value)
        line.append(at(t.number, best))
    for a, b in zip(line, line[1:], strict=False):
        cv2.line(img, a, (b[0], a[1]), (30, 30, 200), 2)
        cv2.line(img, (b[0], a[1]), b, (30, 30, 200), 2)
    cv2.line(img, (m, h - m), (w - m, h - m), (0, 0, 0), 1)
    cv2.putText(img, f"objective per trial (lower is better), {lo:.2f} to {hi:.2f} (above: on "
                "the top edge); red: best so far; grey: pruned", (10, 25), font, 0.5,
                (0, 0, 0), 1, cv2.LINE_AA)
    cv2.putText(img, f"trial 0 to {n}", (m, h - 20), font, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    cv2.imwrite(str(path), img)


def importances(study: Any) -> dict[str, float]:
    """Each parameter's importance (Optuna's fANOVA), or nothing with too few trials."""
    import optuna
    try:
        return dict(optuna.importance.get_param_importances(study))
    except (RuntimeError, ValueError, ZeroDivisionError):
        return {}


def report(study: Any, space: list[Param], out: Path, base: dict[str, Any]) -> str:
    """Writes best.yaml, history.png and report.md to ``out``; returns the report's text.

    best.yaml is ``base`` (the --config file's mapping) with the best trial's values.
    """
    import optuna
    out.mkdir(parents=True, exist_ok=True)
    complete = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    if not complete:
        raise SettingsError("tune: no trial completed, so there is no best overlay")
    best = study.best_trial
    (out / "best.yaml").write_text(
        f"# corral tune: study {study.study_name!r}, best of {len(study.trials)} trials "
        f"(trial {best.number}, objective {best.value:.3f})\n"
        + yaml.safe_dump(merged(base, overlay(best.params)), sort_keys=False))
    history_picture(study, out / "history.png")
    pruned = sum(t.state == optuna.trial.TrialState.PRUNED for t in study.trials)
    lines = [f"# corral tune: {study.study_name}", "",
             f"{len(study.trials)} trials ({len(complete)} complete, {pruned} pruned). "
             f"Best: trial {best.number}, objective {best.value:.3f}.", "",
             "| best trial | value |", "|---|---|"]
    for name in ("success_rate", "mean_s", "mean_success_s", "mean_over_bound", "runs"):
        if name in best.user_attrs:
            lines.append(f"| {name} | {best.user_attrs[name]:.4g} |")
    lines += ["", "| parameter | best | importance |", "|---|---|---|"]
    imp = importances(study)
    for p in space:
        share = f"{imp[p.key]:.3f}" if p.key in imp else "n/a"
        lines.append(f"| {p.key} | {best.params.get(p.key)!r} | {share} |")
    lines += ["", "![history](history.png)", ""]
    text = "\n".join(lines)
    (out / "report.md").write_text(text)
    return text


def evaluate(study_def: Study, best: dict[str, Any], seed: int, count: int) -> str:
    """The defaults and the best overlay on the same ``count`` arenas from ``seed``, once."""
    arenas = [generate(seed + k) for k in range(count)]
    defaults = study_def.run(study_def.settings({}), arenas)
    tuned = study_def.run(study_def.settings(best), arenas)
    d, t = stats(defaults), stats(tuned)
    change = 100 * (t["mean_success_s"] / d["mean_success_s"] - 1)
    return (f"## Evaluation: arenas {seed}-{seed + count - 1}, measured once\n\n"
            + table({"defaults": defaults, "tuned": tuned})
            + f"\nsuccess {100 * d['success_rate']:.1f} % → {100 * t['success_rate']:.1f} %, "
              f"mean time of successes {d['mean_success_s']:.2f} s → "
              f"{t['mean_success_s']:.2f} s ({change:+.1f} %)\n")
