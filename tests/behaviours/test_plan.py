"""Survey and Plan alone (behaviours/plan.py): consistent frames first, then the plan."""

from __future__ import annotations

from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.plan import Plan, Survey
from corral.transport.codec import STOP


def test_survey_waits_for_consistent_frames_then_plan_writes_plan(settings, board):
    survey, plan = Survey(settings.survey), Plan(settings.planner)
    view = dict(blue=[(2.6, 0.2), (3.1, -0.6), (3.6, 0.8)], red=[(3.0, 0.1)])
    for _ in range(settings.survey.frames - 1):
        board.see(**view)
        status, cmd = board.tick(survey)
        assert status == Status.RUNNING and cmd == STOP  # standing still while looking
    board.see(**view)
    assert board.tick(survey)[0] == Status.SUCCESS
    assert board.get(K.SURVEY).counts() == (3, 1, 0)
    assert board.tick(plan)[0] == Status.SUCCESS
    written = board.get(K.PLAN)
    assert written.mode == "optimal" and sorted(written.order) == [0, 1, 2]


def test_survey_gives_up_waiting_after_max_frames(settings, board):
    survey = Survey(settings.survey)
    for k in range(settings.survey.max_frames):
        board.see(blue=[(2.0 + 0.4 * (k % 2), 0.0)])  # never the same twice
        status, _ = board.tick(survey)
    assert status == Status.SUCCESS and board.get(K.SURVEY).counts() == (1, 0, 0)
