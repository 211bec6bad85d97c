"""The blackboard contract (behaviours/blackboard.py) against the access the tree registers."""

from __future__ import annotations

import collections

import py_trees
import pytest

from corral.behaviours import blackboard as K
from corral.behaviours.base import Condition, MissionBehaviour
from corral.trees.mission import command_filters, create_mission_tree
from corral.trees.runner import Runner
from corral.trees.tools.calibrate_drive import calibrate_drive_tree
from corral.trees.tools.calibrate_intake import calibrate_intake_tree


def derived_access(settings) -> tuple[dict[str, set[str]], dict[str, set[str]], set[str]]:
    """Who writes and reads each key, by class, from the blackboard clients themselves."""
    root = create_mission_tree(settings)
    filters = command_filters(settings)
    runner = Runner(root, clock=lambda: 0.0, perceive=lambda: None, send=lambda cmd: None,
                    link_healthy=lambda: True, filters=filters)
    writers, readers = collections.defaultdict(set), collections.defaultdict(set)
    behaviours = set()
    calibrations = (calibrate_drive_tree(settings), calibrate_intake_tree(settings))  # the
    # calibrations' trees share the board
    for node in [*root.iterate(), *(n for tree in calibrations for n in tree.iterate())]:
        if isinstance(node, MissionBehaviour):
            behaviours.add(type(node).__name__)
        for client in node.blackboards:
            for key in client.write:
                writers[key].add(type(node).__name__)
            for key in client.read:
                readers[key].add(type(node).__name__)
    for key in runner.bb.write:
        writers[key].add("Runner")
    for f in filters:
        for key in f.reads:
            readers[key].add(type(f).__name__)
    readers[K.COMMAND].add("Runner")  # the runner reads /command after every tick
    return writers, readers, behaviours


def expanded(names: tuple[str, ...], behaviours: set[str]) -> set[str]:
    return set().union(*({*behaviours} if n == K.EVERY else {n} for n in names))


@pytest.fixture(scope="module")
def access(settings):
    return derived_access(settings)


@pytest.mark.parametrize("key", K.KEYS, ids=lambda k: k.name)
def test_contract_names_each_keys_writers_as_registered(key, access):
    writers, _, behaviours = access
    assert writers[key.name] == expanded(key.writers, behaviours)


@pytest.mark.parametrize("key", K.KEYS, ids=lambda k: k.name)
def test_contract_names_each_keys_readers_as_registered(key, access):
    _, readers, behaviours = access
    assert readers[key.name] == expanded(key.readers, behaviours)


def test_every_key_the_tree_uses_is_in_the_contract(access):
    writers, readers, _ = access
    assert set(writers) | set(readers) <= {k.name for k in K.KEYS}
    assert set(K.INITIAL) <= {k.name for k in K.KEYS}


def test_conditions_and_the_data_gatherers_cannot_write_the_command(settings):
    root = create_mission_tree(settings)
    for node in root.iterate():
        if isinstance(node, Condition) or (isinstance(node, MissionBehaviour)
                                           and not node.commands):
            assert all(K.COMMAND not in c.write for c in node.blackboards), node.name
    conditions = {type(n).__name__ for n in root.iterate() if isinstance(n, Condition)}
    assert {"SafeToMove", "RedInPath", "SideOpen", "DetourAllowed", "BallDone",
            "AtBasket"} <= conditions


def test_a_condition_that_tries_to_drive_is_refused():
    py_trees.blackboard.Blackboard.clear()

    class Drives(Condition):
        def update(self):
            self.drive(forward=1.0)
            return py_trees.common.Status.SUCCESS

    with pytest.raises(AttributeError, match="write access"):
        Drives("drives").tick_once()


def test_the_contract_shows_in_py_trees_own_blackboard_display(settings):
    py_trees.blackboard.Blackboard.clear()
    create_mission_tree(settings)
    text = py_trees.display.unicode_blackboard(display_only_key_metadata=True)
    line = next(row for row in text.splitlines() if K.DODGES in row)
    assert "Detour 1 (rw)" in line and "(r)" in line  # the strategies write, guards read


def test_corral_tree_shows_the_dodge_strategies_and_the_contract(capsys):
    from corral.trees.cli import main
    assert main(["tree"]) == 0
    tree = capsys.readouterr().out
    for name in ("Side open 1?", "Lane dodge 1", "Detour allowed 1?", "Detour 1",
                 "Back out 1", "Detour home"):
        assert name in tree
    assert main(["tree", "--blackboard"]) == 0
    contract = capsys.readouterr().out
    assert f"{K.DODGES}  (dict[str, DodgeMemory])" in contract
    assert "written by BackOut, Detour, LaneDodge" in contract


def test_the_quicker_client_keeps_py_trees_checks_and_its_activity_stream():
    py_trees.blackboard.Blackboard.clear()
    writer = K.Client(name="writer")
    writer.register_key(key=K.CLOCK, access=py_trees.common.Access.WRITE)
    reader = K.Client(name="reader")
    reader.register_key(key=K.CLOCK, access=py_trees.common.Access.READ)
    with pytest.raises(KeyError, match="does not yet exist"):
        reader.get(K.CLOCK)
    assert writer.set(K.CLOCK, 1.5) and reader.get(K.CLOCK) == 1.5
    with pytest.raises(AttributeError, match="does not have read/write access"):
        reader.get(K.POSE)
    with pytest.raises(AttributeError, match="does not have write access"):
        reader.set(K.CLOCK, 2.0)
    assert not writer.set(K.CLOCK, 3.0, overwrite=False) and reader.get(K.CLOCK) == 1.5
    py_trees.blackboard.Blackboard.enable_activity_stream()
    try:
        writer.set(K.CLOCK, 4.0)
        assert reader.get(K.CLOCK) == 4.0
        kinds = [item.activity_type for item in py_trees.blackboard.Blackboard.activity_stream.data]
        assert kinds == ["WRITE", "READ"]
    finally:
        py_trees.blackboard.Blackboard.disable_activity_stream()
        py_trees.blackboard.Blackboard.clear()
