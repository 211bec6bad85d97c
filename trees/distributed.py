"""Missions as Ray tasks: ``corral bench --ray`` and ``corral tune`` on one machine or a cluster.

Ray is optional (``pip install '.[scale]'``): nothing imports it until ``--ray`` asks. Each
mission is one task. A worker that dies costs that task a retry (``max_retries``), not the
bench. The code reaches the workers as the task's ``working_dir`` (this checkout, less the
runs and caches), so a cluster needs only Python and the same packages, not a copy of
corral. Results come back in the order the work was given, as the process pool's do, and
are the same run for run: a mission is a pure function of its settings and its arena.
"""

from __future__ import annotations

import contextlib
import socket
import subprocess
import sys
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from trees.settings import SettingsError

ROOT = Path(__file__).resolve().parents[1]
EXCLUDES = [".git", "runs", "out", "build", "*.egg-info", "__pycache__", ".pytest_cache",
            ".ruff_cache", ".hypothesis", "docs/*.png"]
RETRIES = 3  # a task whose worker died is run again this many times
LOCAL = "local"  # ``--ray`` with no address: a Ray started for this run on this machine


def _ray() -> Any:
    """The ray module, or a one-line error that says how to install it."""
    try:
        import ray
    except ImportError as exc:
        raise SettingsError("--ray: Ray is not installed; install the scale extra: "
                            "pip install -e '.[scale]'") from exc
    return ray


@contextlib.contextmanager
def local_cluster(temp_dir: str, nodes: int = 2, cpus: int = 1) -> Iterator[str]:
    """A Ray cluster on this machine, each node its own ``ray start`` process; its address.

    The head, then ``nodes - 1`` worker nodes joining it, ``cpus`` each, all on 127.0.0.1;
    ``ray stop --force`` afterwards. The cluster path of ``--ray`` without a second machine.
    """
    cli = [sys.executable, "-m", "ray.scripts.scripts"]
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"127.0.0.1:{port}"
    common = [f"--num-cpus={cpus}", "--node-ip-address=127.0.0.1", "--disable-usage-stats"]
    subprocess.run([*cli, "start", "--head", f"--port={port}", "--include-dashboard=false",
                    f"--temp-dir={temp_dir}", *common], check=True, capture_output=True,
                   timeout=180)
    try:
        for _ in range(nodes - 1):
            subprocess.run([*cli, "start", f"--address={address}", *common], check=True,
                           capture_output=True, timeout=180)
        yield address
    finally:
        subprocess.run([*cli, "stop", "--force"], capture_output=True, timeout=180)


def _reachable(address: str) -> None:
    """A one-line SettingsError when nothing listens at a HOST:PORT (or ray://) address.

    Ray's own client aborts the process (a C++ check) when the head is not there, so the
    address is tried first; ``auto`` is left to Ray, which raises.
    """
    hostport = address.removeprefix("ray://")
    host, _, port = hostport.rpartition(":")
    if not host or not port.isdigit():
        if address != "auto":
            raise SettingsError(f"--ray {address}: expected HOST:PORT, ray://HOST:PORT or "
                                "auto")
        return
    try:
        socket.create_connection((host, int(port)), timeout=3.0).close()
    except OSError as exc:
        raise SettingsError(f"--ray {address}: no Ray head answers there ({exc.strerror or exc}"
                            "); start one with: ray start --head --port=PORT") from None


@contextlib.contextmanager
def connected(address: str | None, cpus: int | None = None) -> Iterator[Any]:
    """Ray, initialised for this run: a local Ray (``address`` None) or a cluster's.

    ``address`` is whatever ``ray.init`` takes: ``auto`` inside a cluster, ``HOST:PORT`` of
    a head's GCS, or ``ray://HOST:10001`` for Ray Client. Shut down afterwards if this run
    started it.
    """
    ray = _ray()
    started = not ray.is_initialized()
    if started and address is not None:
        _reachable(address)
    if started:
        try:
            ray.init(address=address, num_cpus=cpus if address is None else None,
                     runtime_env={"working_dir": str(ROOT), "excludes": EXCLUDES},
                     include_dashboard=False, log_to_driver=False,
                     logging_level="ERROR")
        except (ConnectionError, ValueError, RuntimeError) as exc:
            raise SettingsError(f"--ray {address or '(local)'}: could not connect to Ray: "
                                f"{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}"
                                ) from exc
    try:
        yield ray
    finally:
        if started:
            ray.shutdown()


def ray_map(fn: Callable[[Any], Any], work: Sequence[Any], address: str | None,
            done: Callable[[int], None], cpus: int | None = None) -> list[Any]:
    """``fn`` over ``work`` as Ray tasks, in ``work``'s order; ``done(n)`` after each one."""
    with connected(address, cpus) as ray:
        task = ray.remote(max_retries=RETRIES, num_cpus=1)(fn)
        pending = {task.remote(item): k for k, item in enumerate(work)}
        results: list[Any] = [None] * len(work)
        finished = 0
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                results[pending.pop(ref)] = ray.get(ref)
                finished += 1
                done(finished)
        return results
