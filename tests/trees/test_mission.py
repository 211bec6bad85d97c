"""The whole tree (trees/mission.py): its shape, scripted Observations through it, whole
missions."""

from __future__ import annotations

import dataclasses
import json

import py_trees

from corral.behaviours import blackboard as K
from corral.sim.scenario import load_scenario
from corral.transport.codec import STOP
from corral.trees.mission import create_mission_tree
from corral.trees.run.simulate import simulate
from tests.files import SCENARIOS
from tests.mission_harness import Script


def test_tree_has_the_mission_shape(settings):
    root = create_mission_tree(settings)
    text = py_trees.display.ascii_tree(root)
    for name in ("Model the balls", "Safety guard", "Stop", "Run", "Survey, then Plan",
                 "Rotate to ball 1", "AvoidRed 1", "TrackBlue 1", "SearchBlue 1",
                 "Ball 3", "Rotate home", "AvoidRed home", "AlignToGoal", "SearchGoal",
                 "Release", "FollowRoute 1", "Progress guard home", "Every ball held"):
        assert name in text, name
    names = [n.name for n in root.iterate()]
    assert len(names) == len(set(names))  # unique: tree.json snapshots key on them


def test_survey_then_plan_then_the_first_rough_turn(settings):
    script = Script(settings)
    script.tick(settings.survey.frames + settings.confirm.frames)
    assert script.bb(K.PLAN) is not None and script.bb(K.PLAN).mode == "optimal"
    script.tick(2)
    path = json.loads(script.log.getvalue().splitlines()[-1])["running"]
    assert path[-1] in ("Rotate to ball 1", "TrackBlue 1")
    assert script.sent[-1] != STOP


def test_stale_observation_stops_everything_then_the_mission_resumes(settings):
    script = Script(settings)
    script.tick(settings.survey.frames + settings.confirm.frames + 3)
    plan = script.bb(K.PLAN)
    script.stale = True
    script.tick(5)
    assert script.sent[-5:] == [STOP] * 5
    line = json.loads(script.log.getvalue().splitlines()[-1])
    assert line["running"][-1] == "Stop"
    script.stale = False
    script.tick(2)
    assert script.bb(K.PLAN) is plan  # not planned again: resumed, not restarted
    assert script.sent[-1] != STOP


def test_link_down_stops_everything(settings):
    script = Script(settings)
    script.tick(settings.survey.frames + settings.confirm.frames + 3)
    script.healthy = False
    script.tick(3)
    assert script.sent[-3:] == [STOP] * 3


def _ideal(settings):
    return dataclasses.replace(settings, sim=dataclasses.replace(settings.sim, world="ideal"))


def test_the_2019_report_layout_is_completed(settings):
    """In the ideal world: the layout of the 2019 report, rendered."""
    s = simulate(_ideal(settings), load_scenario(SCENARIOS / "report2019.yaml")).summary
    assert s["success"] and s["blue_delivered"] == 3 and s["red_touched"] == 0, s


def _tight_reds(settings, world: str, out=None) -> dict:
    st = dataclasses.replace(settings, sim=dataclasses.replace(settings.sim, world=world,
                                                               perception="render"))
    return simulate(st, load_scenario(SCENARIOS / "tight_reds.yaml"), out).summary


def test_the_tight_reds_layout_rendered_in_the_realistic_world(settings):
    """The known hard layout (red balls crowd every blue one), in the default world, fully
    rendered: every blue ball in without touching a red one."""
    s = _tight_reds(settings, "realistic")
    assert s["success"] and s["blue_delivered"] == 3 and s["red_touched"] == 0, s


def test_the_tight_reds_layout_rendered_in_the_ideal_world(settings):
    s = _tight_reds(settings, "ideal")
    assert s["success"] and s["red_touched"] == 0, s


def _drawn_edges(doc: str) -> set[tuple[str, str]]:
    """(parent, child) names of the drawing in trees/mission.py's docstring, expanded.

    ``i`` stands for balls 1-3 and ``<leg>`` for 1-3, fetch and home.
    """
    import re

    def name(text: str) -> str:
        return re.split(r" \(| — ", text)[0].strip()

    edges: set[tuple[str, str]] = set()
    stack: list[tuple[int, str]] = []
    for line in doc.splitlines():
        if "── " in line:
            depth = line.index("── ")
            node = name(line[depth + 3:])
        elif line.startswith("    ") and line.strip() and line.strip()[0].isupper() \
                and not line.startswith("     ") and ":" not in line.split("(")[0]:
            depth, node = 0, name(line)  # a root: the mission, and AvoidRed drawn once
        else:
            continue
        while stack and stack[-1][0] >= depth:
            stack.pop()
        if stack:
            edges.add((stack[-1][1], node))
        stack.append((depth, node))
    expanded = set()
    for parent, child in edges:
        both = parent + "\n" + child
        if "<leg>" in both:
            expanded |= {(parent.replace("<leg>", leg), child.replace("<leg>", leg))
                         for leg in ("1", "2", "3", "fetch", "home")}
        elif re.search(r"\bi\b", both):
            expanded |= {(re.sub(r"\bi\b", n, parent), re.sub(r"\bi\b", n, child))
                         for n in ("1", "2", "3")}
        else:
            expanded.add((parent, child))
    return expanded


def test_the_drawing_at_the_top_of_mission_py_is_the_tree_corral_tree_prints(settings):
    import corral.trees.mission as mission

    root = create_mission_tree(settings)
    built = {(node.name, child.name) for node in root.iterate() for child in node.children}
    drawn = _drawn_edges(mission.__doc__)
    assert drawn - built == set(), "drawn but not in the tree"
    assert built - drawn == set(), "in the tree but not drawn"
