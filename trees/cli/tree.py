"""``corral tree``: the mission tree printed, with a run's statuses, or the blackboard contract."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from corral.config import key_name
from corral.trees.cli.options import add_config, settings_from
from corral.trees.settings import SettingsError


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``corral tree``'s options."""
    p = sub.add_parser("tree", help="print the mission tree",
                       description="Prints the mission tree; with --status, the statuses of a "
                                   "run's tree.json snapshot.")
    p.add_argument("--ascii", action="store_true", help="ASCII instead of unicode")
    p.add_argument("--status", metavar="FILE", help="tree.json written by 'corral sim --out'")
    p.add_argument("--dot", metavar="FILE", help="write Graphviz dot text (no Graphviz needed)")
    p.add_argument("--blackboard", action="store_true",
                   help="print the blackboard contract: each key, its type, who writes and who "
                        "reads it (tests/behaviours/test_blackboard.py checks it against the tree)")
    add_config(p)
    p.set_defaults(func=handle)


def handle(args: argparse.Namespace) -> int:
    """Prints the tree (with a run's statuses), writes its dot text, or prints the contract."""
    import py_trees

    from corral.trees.mission import create_mission_tree

    root = create_mission_tree(settings_from(args))
    if args.blackboard:
        print(contract_text())
        return 0
    if args.status:
        load_statuses(root, Path(args.status))
    if args.dot:
        Path(args.dot).write_text(py_trees.display.dot_tree(root).to_string())
        print(f"wrote {args.dot}")
        return 0
    show = bool(args.status)
    text = py_trees.display.ascii_tree(root, show_status=show) if args.ascii else \
        py_trees.display.unicode_tree(root, show_status=show)
    print(text)
    return 0


def apply_statuses(root: Any, statuses: object, path: object) -> None:
    """Sets each named behaviour's status from a tree.json snapshot.

    Set each named behaviour's status from a tree.json snapshot; a file that is not one
    is a one-line SettingsError naming it.
    """
    from py_trees.common import Status

    names = [s.name for s in Status]
    if not isinstance(statuses, dict):
        raise SettingsError(f"{path}: expected a mapping of behaviour names to statuses, got "
                            f"{type(statuses).__name__}")
    for name, status in statuses.items():
        if status not in names:
            raise SettingsError(f"{path}: {key_name(name)}: expected one of {', '.join(names)}, "
                                f"got {status!r}")
    for node in root.iterate():
        if node.name in statuses:
            node.status = Status[statuses[node.name]]


def load_statuses(root: Any, path: Path) -> None:
    """Read a tree.json snapshot into the tree's statuses; one line if it is not one."""
    import json

    try:
        statuses = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise SettingsError(f"{path}: expected a tree.json snapshot from 'corral sim --out': "
                            f"{' '.join(str(exc).split())}") from None
    apply_statuses(root, statuses, path)


def contract_text() -> str:
    """The blackboard contract as text: each key, its type, its writers and its readers."""
    from corral.behaviours.blackboard import KEYS

    lines = []
    for key in sorted(KEYS, key=lambda k: k.name):
        kind = key.type if isinstance(key.type, str) else key.type.__name__
        lines += [f"{key.name}  ({kind})  {key.why}",
                  f"    written by {', '.join(key.writers)}",
                  f"    read by    {', '.join(key.readers)}"]
    return "\n".join(lines)
