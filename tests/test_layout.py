"""The shape docs/design.md promises: every behaviour module has its test file naming each of
its behaviours, every pure algorithm its own, and every command its parser beside its
handler in one module of trees/cli/."""

from __future__ import annotations

import importlib
import inspect
import pkgutil

import py_trees
import pytest

import corral.behaviours
import corral.behaviours.algorithms
import corral.trees.cli
from corral.trees.cli import COMMANDS, build_parser
from tests.files import TESTS


def _modules(package) -> list[str]:
    return [m.name for m in pkgutil.iter_modules(package.__path__) if not m.ispkg]


def _behaviours(module_name: str) -> list[type]:
    """The behaviour classes a module of behaviours/ defines."""
    module = importlib.import_module(f"corral.behaviours.{module_name}")
    return [c for c in vars(module).values() if inspect.isclass(c)
            and issubclass(c, py_trees.behaviour.Behaviour) and c.__module__ == module.__name__]


BEHAVIOUR_MODULES = [m for m in _modules(corral.behaviours) if _behaviours(m)]


def test_the_behaviour_modules_are_found():
    assert {"track_blue", "avoid_red", "safety", "base"} <= set(BEHAVIOUR_MODULES)


@pytest.mark.parametrize("module", BEHAVIOUR_MODULES)
def test_every_behaviour_module_has_a_test_file_naming_each_of_its_behaviours(module):
    test_file = TESTS / "behaviours" / f"test_{module}.py"
    assert test_file.is_file(), f"behaviours/{module}.py has no {test_file.relative_to(TESTS)}"
    text = test_file.read_text()
    classes = _behaviours(module)
    # a base the module's own behaviours build on is tested through them
    concrete = [c for c in classes if not any(o is not c and issubclass(o, c) for o in classes)]
    if module == "base":
        concrete = classes  # the bases are this module's whole point
    missing = [c.__name__ for c in concrete if c.__name__ not in text]
    assert not missing, f"{test_file.name} never names {', '.join(missing)}"


@pytest.mark.parametrize("module", [m for m in _modules(corral.behaviours.algorithms)
                                    if m != "pickups"])  # pickups: one dataclass, no logic
def test_every_pure_algorithm_has_its_own_test_file(module):
    assert (TESTS / "behaviours" / "algorithms" / f"test_{module}.py").is_file()


def test_every_command_module_is_on_the_command_line():
    listed = {c.__name__.rsplit(".", 1)[1] for c in COMMANDS}
    assert listed == set(_modules(corral.trees.cli)) - {"options", "__main__"}


def test_each_command_s_handler_is_in_the_module_that_declares_its_parser():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")  # argparse's subparsers
    for module in COMMANDS:
        declared = {name for name, p in sub.choices.items()
                    if p.get_default("func").__module__ == module.__name__}
        assert len(declared) == 1, f"{module.__name__} declares {declared or 'no command'}"
        (name,) = declared
        assert sub.choices[name].get_default("func") is module.handle
    assert len(sub.choices) == len(COMMANDS)


def test_the_readme_is_for_the_person_who_has_the_robot():
    """At most 220 lines, and one table of the latest figures that names its block; the
    history of versions and blocks lives in docs/evaluation.md."""
    import re

    from tests.files import ROOT
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 220
    blocks = re.findall(r"^\| block (\d{4})-(\d{4})", text, flags=re.MULTILINE)
    assert len(blocks) == 1, blocks  # the latest block's table, once
    history = (ROOT / "docs" / "evaluation.md").read_text()
    assert f"| {blocks[0][0]}-{blocks[0][1]} (spent)" in history
    assert not re.search(r"^\| \d{4}-\d{4} \(spent\)", text, flags=re.MULTILINE)
