"""The post-mortem of a failed run (trees/tools/postmortem.py): its class and its evidence.

Table-style on a real World whose events and trace the test writes (the seam: what the
controller believed each tick), then on the mined cases of tests/scenarios/failures/, each
run through the whole tree.
"""

from __future__ import annotations

import dataclasses

from corral.sim.scenario import Scenario, ScenarioBall
from corral.sim.world import Event, World
from corral.trees.tools.postmortem import CLASSES, TickTrace, post_mortem

ARENA = Scenario("t", 5.0, 3.0, (1.0, 0.0, 0.0), ((0.05, 0.3), (0.05, -0.3)),
                 (ScenarioBall("blue", 3.0, 1.0), ScenarioBall("red", 2.0, 0.0)), 3)


def _world(settings) -> World:
    return World(ARENA, dataclasses.replace(settings.sim, world="ideal"))


def _tick(t: float, true=(1.0, 0.0, 0.0), believed=(1.0, 0.0, 0.0), leaf="FollowRoute 1",
          stage="approach", red=(), filtered=(), held=0, balls=()) -> TickTrace:
    return TickTrace(t, leaf, "doing", stage, believed, (t, *true), red, filtered, held, balls)


def test_a_red_touch_names_the_driver_and_how_far_it_believed_itself_from_it(settings):
    w = _world(settings)
    hl = settings.sim.body_length_m / 2
    true = (2.0 - hl - 0.036, 0.0, 0.0)  # the body's front at the ball's surface
    believed = (true[0] - 0.25, 0.0, 0.0)  # it thought itself 0.25 m further back
    red_seen = ((2.0 - believed[0], 0.0),)  # where it remembers the red ball: right
    w.events.append(Event(3.0, "touch", 2.0, 0.0, "red", ball=1))
    trace = [_tick(2.9, true, believed, leaf="FollowRoute 2", red=red_seen,
                   filtered=("Slow near red balls",))]
    pm = post_mortem(w, trace, "RUNNING", {"approach": 3.0}, 120.0)
    assert pm.kind == "red touched"
    assert pm.evidence == ("during FollowRoute 2 (changed by Slow near red balls) at 3.0 s: "
                           "believed 0.25 m off it, truly 0.00 m (pose 0.25 m wrong)")


def test_a_red_ball_it_does_not_remember_is_said_so(settings):
    w = _world(settings)
    w.events.append(Event(3.0, "touch", 2.0, 0.0, "red", ball=1))
    pm = post_mortem(w, [_tick(2.9)], "RUNNING", {}, 120.0)
    assert "not remembered" in pm.evidence


def test_a_red_ball_collected_comes_before_a_touch_and_a_wall(settings):
    w = _world(settings)
    w.events += [Event(1.0, "wall", 0.2, 0.0), Event(2.0, "touch", 2.0, 0.0, "red", ball=1),
                 Event(2.5, "pickup", 2.0, 0.0, "red", ball=1)]
    pm = post_mortem(w, [_tick(0.9), _tick(2.4, leaf="TrackBlue 1")], "RUNNING", {}, 120.0)
    assert pm.kind == "red collected" and pm.evidence.startswith("during TrackBlue 1 at 2.5 s")


def test_a_wall_hit_says_where_it_believed_the_wall_was(settings):
    w = _world(settings)
    hl = settings.sim.body_length_m / 2
    w.wall_hits = 2
    w.events.append(Event(5.0, "wall", hl, 0.0))
    trace = [_tick(4.9, true=(hl, 0.0, 0.0), believed=(hl + 0.3, 0.0, 0.0), leaf="SearchGoal")]
    pm = post_mortem(w, trace, "RUNNING", {}, 120.0)
    assert pm.kind == "wall hit"
    assert pm.evidence == ("2 hits, the first during SearchGoal at 5.0 s: believed 0.30 m "
                           "from the wall (pose 0.30 m wrong)")


def test_the_tree_s_failure_is_a_give_up_naming_the_leaf_and_what_it_did(settings):
    w = _world(settings)
    trace = [_tick(7.0, leaf="SearchGoal", stage="search"), _tick(7.1, leaf="Mission")]
    pm = post_mortem(w, trace, "FAILURE", {"search": 7.0}, 120.0)
    assert pm.kind == "gave up"
    assert pm.evidence == "SearchGoal failed at 7.0 s after 'doing' (0 of 1 delivered)"


def test_out_of_time_names_the_stage_where_the_time_went(settings):
    w = _world(settings)
    w.time = 120.0
    pm = post_mortem(w, [_tick(119.9, leaf="AlignToGoal")], "RUNNING",
                     {"approach": 20.0, "squaring up": 90.0}, 120.0)
    assert pm.kind == "time limit"
    assert pm.evidence.startswith("90.0 s of 120 in squaring up; at the end AlignToGoal")


def test_a_pushed_ball_not_taken_in_says_where_it_lay_as_the_push_ended(settings):
    w = _world(settings)
    w.balls[0].touched = True  # pushed aside, still on the floor
    w.events.append(Event(2.0, "touch", 3.0, 1.0, "blue", ball=0))
    hl = settings.sim.body_length_m / 2
    beside = ((1.5 + hl + 0.036 + 0.04, 0.2), (2.0, 0.0))  # 4 cm ahead, 20 cm aside
    trace = [_tick(1.0, stage="approach"),
             _tick(1.95, true=(1.0, 0.0, 0.0), believed=(1.0, 0.0, 0.0), stage="push"),
             _tick(2.5, true=(1.5, 0.0, 0.0), believed=(1.6, 0.0, 0.0), stage="push",
                   balls=beside, held=1),
             _tick(2.6, stage="home", held=1)]
    pm = post_mortem(w, trace, "SUCCESS", {}, 120.0)
    assert pm.kind == "home short: not taken in"
    assert pm.evidence.startswith("blue ball 1: the push from 1.9 s ended at 2.5 s with it "
                                  "4 cm ahead of the mouth, +20 cm aside")
    assert "pushed 0.60 m by its pose, 0.50 m truly" in pm.evidence
    assert pm.evidence.endswith("the robot believed it held 1")


def test_a_ball_taken_in_and_dropped_outside_the_basket_is_lost_after(settings):
    w = _world(settings)
    w.events += [Event(4.0, "pickup", 3.0, 1.0, "blue", ball=0),
                 Event(9.0, "drop", 0.4, 0.0, detail="0 delivered of 1")]
    pm = post_mortem(w, [_tick(9.0, held=1)], "SUCCESS", {}, 120.0)
    assert pm.kind == "home short: lost after"
    assert pm.evidence == ("blue ball 1 taken in at 4.0 s, dropped at (0.40, 0.00) at 9.0 s, "
                           "outside the basket")


def test_a_ball_the_roller_refused_is_refused_not_merely_pushed(settings):
    w = _world(settings)
    w.balls[0].touched = True
    w.events += [Event(4.0, "refuse", 3.0, 1.0, "blue", "met at 0.50 m/s, 0.10 off", ball=0)]
    pm = post_mortem(w, [_tick(4.0, held=1)], "SUCCESS", {}, 120.0)
    assert pm.kind == "home short: refused"
    assert pm.evidence.startswith("blue ball 1: the roller refused it 1 time, first at 4.0 s "
                                  "(met at 0.50 m/s, 0.10 off)")
    assert pm.evidence.endswith("the robot believed it held 1")


def test_a_ball_knocked_by_another_is_knocked(settings):
    w = _world(settings)
    w.events += [Event(5.0, "knock", 3.1, 1.0, "blue", "by the red ball 1", ball=0)]
    pm = post_mortem(w, [_tick(5.0, held=0)], "SUCCESS", {}, 120.0)
    assert pm.kind == "home short: knocked"
    assert pm.evidence.startswith("blue ball 1 knocked at 5.0 s by the red ball 1")


def test_a_ball_let_go_at_the_basket_that_bounced_out_is_spilled(settings):
    w = _world(settings)
    w.events += [Event(4.0, "pickup", 3.0, 1.0, "blue", ball=0),
                 Event(9.0, "spill", 0.2, 0.0, detail="0 delivered of 1")]
    pm = post_mortem(w, [_tick(9.0, held=1)], "SUCCESS", {}, 120.0)
    assert pm.kind == "home short: spilled"
    assert pm.evidence.startswith("blue ball 1 let go at the basket at 9.0 s bounced back out")


def test_a_ball_never_reached_is_not_found(settings):
    w = _world(settings)
    pm = post_mortem(w, [_tick(1.0, held=0)], "SUCCESS", {}, 120.0)
    assert pm.kind == "home short: not found"
    assert pm.evidence.startswith("blue ball 1 at (3.00, 1.00) never reached (nearest ")


def test_every_class_is_documented_in_the_module_and_the_contract():
    import corral.trees.tools.postmortem as module
    from tests.files import ROOT

    contract = (ROOT / "docs" / "contracts.md").read_text()
    for kind in CLASSES:
        assert f"``{kind}``" in module.__doc__ and f"`{kind}`" in contract, kind



def test_ball_honesty_counts_a_lost_ball_and_a_phantom_as_outside():
    """Table-style: two true blue balls on the floor, the model's balls beside them. A model
    ball within 2σ of its true one is inside; once the model has lost a ball it held, that
    ball counts outside; a model ball with no true one counts outside; a true ball the
    model has never held is not counted."""
    from corral.behaviours.algorithms.balls import IN, RESTING, BallEstimate
    from corral.trees.tools.postmortem import ball_honesty

    def est(k, x, y, sigma=0.02, state=RESTING):
        return BallEstimate(k, "blue", x, y, 0.0, 0.0, ((sigma ** 2, 0.0), (0.0, sigma ** 2)),
                            state, 0.0, 5, None, None, None, 0.0, 0.3, None)

    def tick(model, on_floor=(True, True)):
        return dataclasses.replace(_tick(0.0, balls=((1.0, 0.0), (2.0, 0.0))),
                                   on_floor=on_floor, model=tuple(model))
    colours = ("blue", "blue")
    both = tick([est(0, 1.01, 0.0), est(1, 2.0, 0.01)])
    assert ball_honesty([both], colours) == {"in_2sigma": 1.0, "ticks": 2}
    lost = tick([est(0, 1.01, 0.0)])  # ball 1 held before, gone from the model now
    assert ball_honesty([both, lost], colours) == {"in_2sigma": 0.75, "ticks": 4}
    believed_in = tick([est(0, 1.01, 0.0), est(1, 2.0, 0.0, state=IN)])  # truly still there
    assert ball_honesty([both, believed_in], colours)["in_2sigma"] == 0.75
    phantom = tick([est(0, 1.01, 0.0), est(1, 2.0, 0.0), est(2, 3.0, 1.0)])
    assert ball_honesty([phantom], colours) == {"in_2sigma": round(2 / 3, 4), "ticks": 3}
    never = tick([est(0, 1.01, 0.0)])  # ball 1 never held: not the model's miss
    assert ball_honesty([never], colours) == {"in_2sigma": 1.0, "ticks": 1}
    taken = tick([est(0, 1.01, 0.0)], on_floor=(True, False))  # the world's mouth took it
    assert ball_honesty([both, taken], colours) == {"in_2sigma": 1.0, "ticks": 3}
    far = tick([est(0, 1.2, 0.0), est(1, 2.0, 0.0)])  # 0.2 m off at σ 2 cm: outside
    assert ball_honesty([far], colours) == {"in_2sigma": 0.5, "ticks": 2}
