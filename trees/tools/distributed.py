"""Missions as Ray tasks: ``corral bench --ray`` and ``corral tune`` on one machine or a cluster.

Ray is optional (``pip install '.[scale]'``): nothing imports it until ``--ray`` asks. Each
mission is one task. A worker that dies costs that task a retry (``max_retries``), not the
bench. The code reaches the workers as a ``py_modules`` upload of the ``corral`` package
(its sources, less caches), so a cluster needs only Python and the same packages, not a
copy of corral. Results come back in the order the work was given, as the process pool's
do, and are the same run for run: a mission is a pure function of its settings and arena.

Ray (2.52 on, and by default from 2.61) authenticates with a token. A Ray this module
starts, alone or as a local cluster, gets a token of its own in a temporary folder, handed
to the nodes and the client through ``RAY_AUTH_TOKEN_PATH``; the user's ``~/.ray`` is never
written. A cluster given by address is reached with Ray's standard token lookup.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import socket
import subprocess
import sys
import tempfile
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from corral.trees.settings import SettingsError

# The sources of the ``corral`` package, one folder each under its import name: in a regular
# install ``site-packages/corral/``, in an editable one the checkout's top-level folders.
PACKAGES = ("trees", "behaviours", "perception", "transport", "sim", "config")
SOURCE = Path(__file__).resolve().parents[2]  # trees/tools/distributed.py: the package is 2 up
IGNORED = shutil.ignore_patterns("__pycache__", "*.pyc")
TOKEN_HELP = ("print the head's token with `ray get-auth-token` there, and copy it to "
              "~/.ray/auth_token here or to a file RAY_AUTH_TOKEN_PATH names")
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


RAY_CLI = [sys.executable, "-m", "ray.scripts.scripts"]


def make_token(folder: Path) -> Path:
    """A new Ray token made by Ray itself (``ray get-auth-token --generate``) inside ``folder``.

    Ray writes the token it generates under ``$HOME/.ray``; ``HOME`` is ``folder`` for that
    one call, so the user's own ``~/.ray`` is left alone. Returns the token file.
    """
    folder.mkdir(parents=True, exist_ok=True)
    env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_AUTH_TOKEN")}
    subprocess.run([*RAY_CLI, "get-auth-token", "--generate"], check=True,
                   capture_output=True, timeout=120, env=env | {"HOME": str(folder)})
    return folder / ".ray" / "auth_token"


@contextlib.contextmanager
def token_environment(token: Path) -> Iterator[dict[str, str]]:
    """``os.environ`` with token authentication on ``token`` while inside; the changes.

    Nodes started and Ray clients made inside (this process and its children) all find the
    token through ``RAY_AUTH_TOKEN_PATH``. The environment is put back afterwards.
    """
    changes = {"RAY_AUTH_MODE": "token", "RAY_AUTH_TOKEN_PATH": str(token)}
    saved = {k: os.environ.get(k) for k in [*changes, "RAY_AUTH_TOKEN"]}
    os.environ.pop("RAY_AUTH_TOKEN", None)
    os.environ.update(changes)
    try:
        yield changes
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value


@contextlib.contextmanager
def local_cluster(temp_dir: str, nodes: int = 2, cpus: int = 1) -> Iterator[str]:
    """A Ray cluster on this machine, each node its own ``ray start`` process; its address.

    The head, then ``nodes - 1`` worker nodes joining it, ``cpus`` each, all on 127.0.0.1,
    with token authentication on a token of its own in ``temp_dir``; the client inside the
    ``with`` finds it through ``RAY_AUTH_TOKEN_PATH``. ``ray stop --force`` afterwards. The
    cluster path of ``--ray`` without a second machine.
    """
    token = make_token(Path(temp_dir) / "auth")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"127.0.0.1:{port}"
    common = [f"--num-cpus={cpus}", "--node-ip-address=127.0.0.1", "--disable-usage-stats"]
    with token_environment(token):
        try:
            subprocess.run([*RAY_CLI, "start", "--head", f"--port={port}",
                            "--include-dashboard=false", f"--temp-dir={temp_dir}", *common],
                           check=True, capture_output=True, timeout=180)
            for _ in range(nodes - 1):
                subprocess.run([*RAY_CLI, "start", f"--address={address}", *common],
                               check=True, capture_output=True, timeout=180)
            yield address
        finally:
            subprocess.run([*RAY_CLI, "stop", "--force"], capture_output=True, timeout=180)


def _code(folder: Path) -> str:
    """The ``corral`` package's sources copied into ``folder/corral``, for ``py_modules``."""
    package = folder / "corral"
    for name in PACKAGES:
        shutil.copytree(SOURCE / name, package / name, ignore=IGNORED)
    return str(package)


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
def _held_stderr() -> Iterator[None]:
    """Holds back what Ray's C++ side writes to stderr; passes it on unless Ray raised.

    A refused token makes Ray's GCS client log a warning before it raises, and the one-line
    error says all of it.
    """
    sys.stderr.flush()
    saved = os.dup(2)
    with tempfile.TemporaryFile() as held:
        os.dup2(held.fileno(), 2)
        try:
            yield
        finally:
            os.dup2(saved, 2)
            os.close(saved)
        held.seek(0)
        sys.stderr.buffer.write(held.read())
        sys.stderr.flush()


def _first_line(exc: BaseException) -> str:
    return str(exc).splitlines()[0] if str(exc) else type(exc).__name__


@contextlib.contextmanager
def connected(address: str | None, cpus: int | None = None) -> Iterator[Any]:
    """Ray, initialised for this run: a local Ray (``address`` None) or a cluster's.

    ``address`` is whatever ``ray.init`` takes: ``auto`` inside a cluster, ``HOST:PORT`` of
    a head's GCS, or ``ray://HOST:10001`` for Ray Client. A local Ray gets a token of its own
    for the run; a cluster's token is found the standard way (``RAY_AUTH_TOKEN``,
    ``RAY_AUTH_TOKEN_PATH``, ``~/.ray/auth_token``), and a missing or wrong one is one line
    saying where it goes. Shut down afterwards if this run started it.
    """
    ray = _ray()
    if ray.is_initialized():
        yield ray
        return
    if address is not None:
        _reachable(address)
    with tempfile.TemporaryDirectory(prefix="corral-ray-") as temp, \
            token_environment(make_token(Path(temp))) if address is None \
            else contextlib.nullcontext():
        try:
            with _held_stderr():
                ray.init(address=address, num_cpus=cpus if address is None else None,
                         runtime_env={"py_modules": [_code(Path(temp))]},
                         include_dashboard=False, log_to_driver=False,
                         logging_level="ERROR")
        except ray.exceptions.AuthenticationError as exc:
            problem = ("refused this machine's token" if "InvalidAuthToken" in str(exc)
                       else "wants a token and this machine has none")
            raise SettingsError(f"--ray {address}: the cluster {problem}; {TOKEN_HELP}"
                                ) from None
        except (ConnectionError, ValueError, RuntimeError) as exc:
            raise SettingsError(f"--ray {address or '(local)'}: could not connect to Ray: "
                                f"{_first_line(exc)}") from exc
        try:
            yield ray
        finally:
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
