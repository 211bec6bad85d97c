"""Survey, then Plan: look first, plan the whole route, and know which stages are left."""

from __future__ import annotations

from py_trees.common import Status

from corral.behaviours.algorithms.balls import IN, BallEstimate
from corral.behaviours.algorithms.order import Plan as Order
from corral.behaviours.algorithms.order import PlannerSettings, Routed, make_plan
from corral.behaviours.base import MissionBehaviour
from corral.behaviours.blackboard import PLAN, SURVEY, SURVEY_FRAMES
from corral.perception.geometry import Point, Pose2, from_frame
from corral.perception.survey import SurveySettings, survey


class Survey(MissionBehaviour):
    """Stands still collecting frames until enough agree, then writes the survey.

    Stands still collecting frames until enough agree (the 2019 cor_init); after
    ``max_frames`` it plans with the latest frame rather than wait for ever.
    """

    stage = "survey"

    reads = (SURVEY_FRAMES,)
    writes = (SURVEY_FRAMES, SURVEY)

    def __init__(self, survey_settings: SurveySettings, name: str = "Survey") -> None:
        super().__init__(name)
        self.survey_settings = survey_settings

    def update(self) -> Status:
        """Adds this frame; SUCCESS once enough frames agree."""
        if self.bb.get(SURVEY) is not None:
            return Status.SUCCESS
        frames = [*self.bb.get(SURVEY_FRAMES), self.obs]
        self.bb.set(SURVEY_FRAMES, frames)
        result = survey(frames, self.survey_settings)
        if result is None and len(frames) >= self.survey_settings.max_frames:
            result = frames[-1]
        if result is None:
            self.drive()
            return Status.RUNNING
        self.bb.set(SURVEY, result)
        return Status.SUCCESS


class Plan(MissionBehaviour):
    """Plans once from the survey and writes ``/plan``; ``routed`` costs the legs it routes."""

    stage = "survey"

    commands = False  # gathers data (or plans): never moves the robot
    reads = (SURVEY, PLAN)
    writes = (PLAN,)

    def __init__(self, planner: PlannerSettings, routed: Routed | None = None,
                 name: str = "Plan") -> None:
        super().__init__(name)
        self.planner, self.routed = planner, routed

    def update(self) -> Status:
        """Plans once from the survey."""
        if self.bb.get(PLAN) is None:
            self.bb.set(PLAN, make_plan(self.bb.get(SURVEY), self.planner, self.routed))
        self.feedback_message = self.bb.get(PLAN).mode
        return Status.SUCCESS


def stage_done(plan: Order | None, stage: int, collected: int, skipped: int) -> bool:
    """True when stage ``stage`` needs no more work.

    Stage ``stage`` needs no more work: the plan has fewer stages, or enough balls were
    taken in (those on the way included) or given up.
    """
    return plan is None or stage >= plan.stages or \
        collected + skipped >= plan.balls_after(stage)


def planned_left(plan: Order | None, start: Pose2, taken: tuple[int, ...]) -> list[Point]:
    """The planned balls not taken in yet, where the survey saw them, world frame."""
    return [] if plan is None else [from_frame(t, start[:2], start[2])
                                    for k, t in enumerate(plan.targets) if k not in taken]


def planned_target(plan: Order | None, stage: int, start: Pose2, taken: tuple[int, ...] = (),
                   balls: tuple[BallEstimate, ...] = ()) -> Point | None:
    """Where stage ``stage``'s ball is, world frame, or None.

    Where the ball model says it comes to rest (a ball the body brushed rolled on), else
    where it was seen in the survey (taken at the known ``start`` pose); if that ball was
    already taken in (the tracker met another first), the next planned one not taken;
    None for a stage searched for after the plan, or when every planned ball is in.
    """
    if plan is None:
        return None
    n = len(plan.targets)  # an earlier stage that took another ball left its own one out
    left = [k for k in (*range(stage, n), *range(min(stage, n))) if k not in taken]
    if not left:
        return None
    tracked = [b for b in balls if b.target == left[0] and b.state != IN]
    return tracked[0].stop() if tracked else from_frame(plan.targets[left[0]], start[:2],
                                                        start[2])
