"""corral bench --ray on a real two-node Ray cluster, and corral tune with a real Optuna study."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import optuna
import pytest
import yaml

from corral.sim.scenario import EVALUATION_BLOCKS
from corral.trees.settings import SettingsError, load_settings
from corral.trees.tools.tune import Study, load_space, score, tuning_arenas
from tests.command import CORRAL, corral
from tests.files import ROOT


def _corral(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    return corral(*args, cwd=cwd, timeout=600)  # a Ray cluster starts slowly


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _without_paths(runs: dict) -> dict:
    """runs.json less what names the folder it was written to (each run's picture)."""
    return {p: [{k: v for k, v in r.items() if k != "picture"} for r in rs]
            for p, rs in runs.items()}


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """A Ray head and a second worker node, each its own `ray start` process, one CPU each,
    with token authentication; HOME is a fresh folder, to see that nothing lands in ~/.ray."""
    from corral.trees.tools.distributed import local_cluster
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("HOME", str(tmp_path_factory.mktemp("home")))
        with local_cluster(str(tmp_path_factory.mktemp("ray"))) as address:
            yield address


def test_the_local_cluster_has_a_token_of_its_own_not_the_user_s(cluster):
    token = Path(os.environ["RAY_AUTH_TOKEN_PATH"])
    assert os.environ["RAY_AUTH_MODE"] == "token"
    assert len(token.read_text().strip()) >= 32 and token.stat().st_mode & 0o077 == 0
    assert not (Path(os.environ["HOME"]) / ".ray").exists()


@pytest.mark.parametrize(("token", "says"), [
    ({}, "the cluster wants a token and this machine has none"),
    ({"RAY_AUTH_TOKEN": "0" * 64}, "the cluster refused this machine's token"),
])
def test_a_token_missing_or_wrong_is_one_line_saying_where_it_goes(cluster, tmp_path, token,
                                                                    says):
    env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_AUTH_TOKEN")}
    proc = subprocess.run([*CORRAL, "bench", "--count", "1", "--perception", "model",
                           "--ray", cluster], capture_output=True, text=True, timeout=300,
                          env=env | {"HOME": str(tmp_path)} | token)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.startswith(f"corral: error: --ray {cluster}: {says}")
    assert "~/.ray/auth_token" in proc.stderr and "RAY_AUTH_TOKEN_PATH" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_bench_on_a_two_node_cluster_gives_the_process_pool_s_runs(cluster, tmp_path):
    nodes = subprocess.run(
        [sys.executable, "-c", f"import ray; ray.init(address={cluster!r}, "
         "logging_level='ERROR'); print(sum(n['Alive'] for n in ray.nodes()))"],
        capture_output=True, text=True, timeout=180)
    assert nodes.stdout.strip().splitlines()[-1] == "2", nodes.stderr
    common = ["bench", "--count", "4", "--seed", "0", "--perception", "model"]
    on_ray = _corral(*common, "--ray", cluster, "--out", str(tmp_path / "ray"))
    assert on_ray.returncode == 0, on_ray.stderr
    assert "bench: 4/4 runs done" in on_ray.stderr  # progress as missions complete
    pool = _corral(*common, "--jobs", "2", "--out", str(tmp_path / "pool"))
    assert pool.returncode == 0, pool.stderr
    a = json.loads((tmp_path / "ray" / "runs.json").read_text())
    b = json.loads((tmp_path / "pool" / "runs.json").read_text())
    assert len(a["optimal"]) == 4 and _without_paths(a) == _without_paths(b)
    table = [line for line in on_ray.stdout.splitlines() if line.startswith("|")]
    assert table and table == [line for line in pool.stdout.splitlines()
                               if line.startswith("|")]


def test_bench_on_a_local_ray_leaves_the_user_s_ray_folder_alone(tmp_path):
    """`--ray` alone starts a Ray for the run with a token of its own, not ~/.ray's."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_AUTH")}
    common = [*CORRAL, "bench", "--count", "2", "--perception", "model", "--jobs", "2"]
    on_ray = subprocess.run([*common, "--ray", "--out", str(tmp_path / "ray")],
                            capture_output=True, text=True, timeout=600,
                            env=env | {"HOME": str(tmp_path)})
    assert on_ray.returncode == 0, on_ray.stderr
    assert not (tmp_path / ".ray").exists()
    pool = _corral(*common[len(CORRAL):], "--out", str(tmp_path / "pool"))
    assert pool.returncode == 0, pool.stderr
    assert _without_paths(json.loads((tmp_path / "ray" / "runs.json").read_text())) == \
        _without_paths(json.loads((tmp_path / "pool" / "runs.json").read_text()))


def dies_once(marker: str) -> str:
    """A task whose first worker dies (the process exits); the retry finds the marker."""
    path = Path(marker)
    if not path.exists():
        path.write_text("died once")
        os._exit(1)
    return "done on the retry"


def test_a_task_whose_worker_dies_is_retried_not_lost(cluster, tmp_path):
    from corral.trees.tools.distributed import ray_map
    counts: list[int] = []
    marker = tmp_path / "marker"
    out = ray_map(dies_once, [str(marker)], cluster, counts.append)
    assert out == ["done on the retry"] and counts == [1] and marker.exists()


def test_bench_ray_without_a_cluster_there_is_one_line(tmp_path):
    proc = _corral("bench", "--count", "1", "--seed", "0", "--perception", "model", "--ray",
                   f"127.0.0.1:{_free_port()}")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.startswith("corral: error: --ray 127.0.0.1:")
    assert len(proc.stderr.strip().splitlines()) == 1


# -- corral tune ----------------------------------------------------------------------------

SPACE = {"behaviours.track.far_m": {"low": 0.8, "high": 1.3},
         "behaviours.rotate.translate": {"choices": ["none", "home"]}}


def test_tune_a_study_writes_the_best_overlay_and_resumes(tmp_path):
    space = tmp_path / "space.yaml"
    space.write_text(yaml.safe_dump(SPACE))
    args = ["tune", "--space", str(space), "--count", "2", "--seed", "0", "--chunks", "2",
            "--pool", "--jobs", "2", "--out", str(tmp_path / "out")]
    first = _corral(*args, "--trials", "3")
    assert first.returncode == 0, first.stderr
    assert first.stdout.count("trial ") >= 3 and "importance" in first.stdout
    study = optuna.load_study(study_name="corral",
                              storage=f"sqlite:///{tmp_path / 'out' / 'study.db'}")
    assert len(study.trials) == 3
    again = _corral(*args, "--trials", "4")  # the same storage: one more trial, not four
    assert again.returncode == 0, again.stderr
    study = optuna.load_study(study_name="corral",
                              storage=f"sqlite:///{tmp_path / 'out' / 'study.db'}")
    assert len(study.trials) == 4
    best = load_settings(tmp_path / "out" / "best.yaml")  # a --config overlay that loads
    assert best.behaviours.track.far_m == pytest.approx(study.best_params[
        "behaviours.track.far_m"]) and 0.8 <= best.behaviours.track.far_m <= 1.3
    assert best.behaviours.rotate.translate == study.best_params["behaviours.rotate.translate"]
    assert best.sim.perception == load_settings().sim.perception  # the command line's stays out
    assert (tmp_path / "out" / "history.png").stat().st_size > 1000
    report = (tmp_path / "out" / "report.md").read_text()
    assert "behaviours.track.far_m" in report and f"{len(study.trials)} trials" in report


def test_tune_prunes_a_trial_clearly_worse_after_part_of_its_arenas():
    """The real study and pruner: after a good trial, one crawling at a tenth of the speed
    is stopped after its first chunk of arenas, not run on all of them."""
    crawl = {"low": 0.1, "high": 1.0}  # the reflexes' speed, and the routes'
    space = load_space_from(SPACE | {"behaviours.track.far_speed": crawl,
                                     "behaviours.track.medium_speed": crawl,
                                     "behaviours.route.speed": crawl})
    study_def = Study(space, tuning_arenas(0, 2), None, {"sim": {"perception": "model"}},
                      chunks=2, jobs=2)
    study = optuna.create_study(pruner=optuna.pruners.MedianPruner(n_startup_trials=1,
                                                                   n_warmup_steps=0))
    for speed in (1.0, 0.1):
        study.enqueue_trial({"behaviours.track.far_m": 1.0, "behaviours.rotate.translate": "home",
                             **{k: speed for k in ("behaviours.track.far_speed",
                                                   "behaviours.track.medium_speed",
                                                   "behaviours.route.speed")}})
    study.optimize(study_def.objective_of, n_trials=2)
    good, slow = study.trials
    assert good.state == optuna.trial.TrialState.COMPLETE and good.user_attrs["runs"] == 2
    assert slow.state == optuna.trial.TrialState.PRUNED and slow.user_attrs["runs"] == 1


def load_space_from(data: dict) -> list:
    import tempfile
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
        yaml.safe_dump(data, f)
    try:
        return load_space(Path(f.name), None)
    finally:
        os.unlink(f.name)


def test_tune_refuses_evaluation_arenas():
    with pytest.raises(SettingsError, match="not all tuning arenas"):
        tuning_arenas(990, 20)
    proc = _corral("tune", "--space", "docs/tune-space.yaml", "--seed",
                   str(EVALUATION_BLOCKS[0].start),
                   cwd=ROOT)
    assert proc.returncode == 2 and "not all tuning arenas" in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1


def test_tune_a_storage_it_cannot_open_is_one_line(tmp_path):
    proc = _corral("tune", "--space", "docs/tune-space.yaml", "--count", "2", "--pool",
                   "--storage", "nosuch://db", "--out", str(tmp_path),
                   cwd=ROOT)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.startswith("corral: error: --storage nosuch://db: cannot open")


@pytest.mark.parametrize(("entry", "says"), [
    ({"behaviours.track.nope": {"low": 0, "high": 1}}, "nope: unknown key"),
    ({"behaviours.track.far_m": {"low": 2, "high": 1}}, "must be below high"),
    ({"behaviours.track.far_m": {"low": 0.5, "high": 9.0}}, "far_m"),  # outside its range
    ({"behaviours.track.far_m": [0.5, 1.0]}, "expected {low"),
    ({"behaviours.rotate.translate": {"choices": ["home", "sideways"]}}, "translate"),
])
def test_a_search_space_mistake_is_one_line_naming_the_key(entry, says):
    with pytest.raises(SettingsError, match=says) as err:
        load_space_from(entry)
    assert "\n" not in str(err.value)


def test_the_objective_counts_a_success_rate_below_the_floor_as_a_failure():
    ok = {"success": True, "time_s": 20.0}
    bad = {"success": False, "time_s": 5.0}  # a run that ended early on a red ball
    assert score([ok, ok], "mean_time", 0.5, 120.0) == 20.0
    assert score([ok, bad], "mean_time", 0.5, 120.0) == pytest.approx(70.0)  # at the limit
    assert score([ok, bad], "mean_success_time", 0.5, 120.0) == 20.0
    assert score([ok, bad], "mean_time", 0.9, 120.0) == pytest.approx(120.0 * 1.4)
    assert score([ok, bad], "mean_time", 0.9, 120.0) > score([ok] * 9 + [bad], "mean_time",
                                                             0.9, 120.0)
