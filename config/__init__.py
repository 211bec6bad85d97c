"""Configuration files: ``default.yaml`` holds every tunable of corral; and the one way YAML
files (settings and scenarios) are read, so a bad file always reads as one line."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml


def read_yaml(path: Path, error: type[Exception]) -> Any:
    """The parsed file, or ``error`` with one line naming the file and the problem."""
    try:
        text = path.read_text()
    except OSError as exc:
        raise error(f"{path}: cannot read: {exc.strerror or exc}") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None)
        raise error(f"{path}: invalid YAML{where}" + (f": {problem}" if problem else "")
                    ) from None
