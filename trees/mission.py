"""The whole mission, on one screen.

    Mission (Parallel: all four every tick)
    ├── Confirm balls: only balls seen in two frames running reach the decisions
    ├── Localise: dead reckoning from the known start, corrected by the landmarks seen
    ├── Remember red balls (seen, kept by the pose in the blind zone, the survey's by pose)
    └── Safely
        ├── Safety guard: fresh observation and link up, else Stop (halts the run)
        └── Run (Sequence, memory)
            ├── Survey, then Plan
            ├── Ball i, for each planned ball: done? else RotateRoughAngle(i), then
            │       Unstick (wanted motion, no progress: step out a free way; given up after two),
            │       AvoidRed (red ball in the path? dodge, turn back), else TrackBlue,
            │       else BackOff (too near to be seen), else SearchBlue
            ├── RotateRoughAngle(home)
            ├── at the basket? else Unstick, else AvoidRed when blocked, else AlignToGoal,
            │       else BackOff (too near to see the green balls), else SearchGoal
            └── Release

    After the tree, in the runner's path to the wheels (never applied to STOP):
    Slow near red balls: a red ball near the path ahead caps the forward command
    Keep off red balls: the motion toward a red ball beside the body is taken out
    Keep off the walls: the motion toward a near wall is taken out of the command

Progress lives on the blackboard (survey, plan, balls collected, turns made), so when the
safety guard halts the run and later lets it go, finished steps pass at once and the
mission resumes where it stopped.
"""

from __future__ import annotations

import py_trees
from py_trees.common import ParallelPolicy
from py_trees.composites import Parallel, Selector, Sequence
from py_trees.decorators import Inverter

from behaviours.align_goal import AlignToGoal, AtBasket
from behaviours.avoid_red import KeepOffRed, SlowNearRed, avoid_red
from behaviours.localise import Localise
from behaviours.memory import ConfirmBalls, RememberRed
from behaviours.plan import BallDone, Plan, Survey
from behaviours.progress import Unstick
from behaviours.release import Release
from behaviours.rotate import HOME, RotateRoughAngle
from behaviours.safety import SafeToMove, Stop
from behaviours.search import BackOff, SearchBlue, SearchGoal
from behaviours.track_blue import TrackBlue
from behaviours.walls import KeepOffWalls
from trees.runner import CommandFilter
from trees.settings import Settings


def collect_ball(i: int, st: Settings) -> py_trees.behaviour.Behaviour:
    b = st.behaviours
    approach = Selector(f"Approach ball {i + 1}", memory=False, children=[
        Unstick(b.progress, f"{i + 1}", i, b.drive, b.arena, b.avoid.keep_off_m),
        avoid_red(b.avoid, b.drive, b.arena, b.track.corridor_m, f"{i + 1}"),
        TrackBlue(i, b.track, b.drive, b.arena.start),
        BackOff(i, b.search, b.arena.start),
        SearchBlue(i, b.search, b.drive, b.arena.start)])
    return Selector(f"Ball {i + 1}", memory=False, children=[
        BallDone(i),
        Sequence(f"Collect ball {i + 1}", memory=True, children=[
            RotateRoughAngle(i, b.rotate, b.drive, start=b.arena.start), approach])])


def create_mission_tree(st: Settings) -> py_trees.behaviour.Behaviour:
    b = st.behaviours
    guard = Sequence("Safety guard", memory=False, children=[
        Inverter("Unsafe?", SafeToMove(b.safety)), Stop("Stop")])
    home = Selector("Approach the basket", memory=False, children=[
        AtBasket(), Unstick(b.progress, "home", None, b.drive, b.arena, b.avoid.keep_off_m),
        avoid_red(b.avoid, b.drive, b.arena, b.track.corridor_m, "home", b.align.handoff_m),
        AlignToGoal(b.align, b.drive, b.arena),
        BackOff(None, b.search, b.arena.start, (b.arena.green_x_m, 0.0)),
        SearchGoal(b.search, b.drive)])
    basket = (b.arena.green_x_m + b.align.handoff_m, 0.0)  # where the approach is aimed
    run = Sequence("Run", memory=True, children=[
        Sequence("Survey, then Plan", memory=True, children=[
            Survey(st.survey), Plan(st.planner)]),
        *(collect_ball(i, st) for i in range(st.planner.expected_blue)),
        RotateRoughAngle(HOME, b.rotate, b.drive, basket=basket),
        home,
        Release(b.release)])
    safely = Selector("Safely", memory=False, children=[guard, run])
    return Parallel("Mission", policy=ParallelPolicy.SuccessOnSelected([safely],
                                                                        synchronise=False),
                    children=[ConfirmBalls(st.confirm, b.drive),
                              Localise(b.localise, b.arena, b.drive),
                              RememberRed(b.memory), safely])


def command_filters(st: Settings) -> list[CommandFilter]:
    """What adjusts the tree's command on its way to the wheels, in order."""
    b = st.behaviours
    return [SlowNearRed(b.avoid), KeepOffRed(b.avoid, b.arena), KeepOffWalls(b.arena)]
