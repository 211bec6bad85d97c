"""The ``corral`` command as the tests start it: this interpreter, the installed package."""

import subprocess
import sys
from pathlib import Path

CORRAL = [sys.executable, "-m", "corral.trees.cli"]


def corral(*args: str, cwd: Path | None = None,
           timeout: float = 300) -> subprocess.CompletedProcess:
    """``corral ARGS...`` run to its end (at most ``timeout`` s), its output captured as text."""
    return subprocess.run([*CORRAL, *args], capture_output=True, text=True, timeout=timeout,
                          cwd=cwd)
