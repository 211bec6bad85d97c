"""The whole mission, on one screen.

Each line names a node as ``corral tree`` prints it (tests/trees/test_mission.py holds the
two to each other); ``i`` stands for each planned ball (1, 2, 3), and ``<leg>`` for a ball,
``fetch`` or ``home``.

    Mission (Parallel: every child every tick; done when Safely is)
    ├── Confirm balls — only balls seen in enough recent frames reach the decisions
    ├── Localise — a pose filter: the commands through latency and response, corrected by
    │   the landmarks seen; the pose with its covariance, the drive's gains and response
    ├── Model the balls — each ball's place, roll and σ; the body's pushes and the mouth's
    │   take-ins predicted; the red ones near the body for the decisions that keep off them
    ├── Watch pick-ups — a ball seen on the floor where one was taken in is missing
    └── Safely (Selector)
        ├── Safety guard — fresh observation and link up, else Stop (halts the run)
        │   ├── Unsafe? (Inverter)
        │   │   └── Fresh observation, link up?
        │   └── Stop
        └── Run (Sequence, memory)
            ├── Survey, then Plan
            │   ├── Survey
            │   └── Plan
            ├── Ball i (for each planned ball)
            │   ├── Ball i done?
            │   └── Collect ball i (Sequence, memory)
            │       ├── Rotate to ball i
            │       └── Approach ball i (Selector: the first child that runs drives)
            │           ├── Fix the pose i — σ too large to pass safely: look for landmarks
            │           ├── Unstick i — wanted motion, no progress: step out a free way
            │           ├── Progress guard i — a leg that stalls is put on a route
            │           ├── FollowRoute i — a route round the red balls it remembers
            │           ├── AvoidRed i — a red ball in the path: dodge it (below)
            │           ├── TrackBlue i — turn toward the ball and push it in
            │           ├── Back off ball i — too near to be seen
            │           └── SearchBlue i
            ├── Check pick-up i (after each ball) — an unsure pick-up is looked at
            └── Until none spilled (Retry: a spill found goes round again)
                └── Deliver (Sequence, memory)
                    ├── Every ball held
                    │   ├── Every ball held? (held or let go)
                    │   ├── Until all held (SuccessIsRunning)
                    │   │   └── Fetch the rest
                    │   │       ├── Fix the pose fetch
                    │   │       ├── Unstick fetch
                    │   │       ├── Progress guard fetch
                    │   │       ├── FollowRoute fetch — a route to a ball known missing
                    │   │       ├── A blue ball seen
                    │   │       │   ├── Blue ball in view?
                    │   │       │   └── Reach it
                    │   │       │       ├── AvoidRed fetch
                    │   │       │       └── TrackBlue 4
                    │   │       └── SearchFromVantage — look again from vantage points
                    │   └── Go home without the rest
                    ├── Homeward — what it holds is decided: a halt does not fetch again
                    ├── Rotate home
                    ├── Approach the basket
                    │   ├── At the basket?
                    │   ├── Fix the pose home
                    │   ├── Unstick home
                    │   ├── Progress guard home
                    │   ├── FollowRoute home
                    │   ├── AvoidRed home
                    │   ├── AlignToGoal — square up on the two green balls, on the way in
                    │   ├── Back off the basket — too near to see the green balls
                    │   └── SearchGoal — never gives up: looks again from farther off
                    ├── Release
                    └── Check the release — back off, look: a ball bounced back out?

    AvoidRed <leg> (SuccessIsFailure: a dodge done lets the leg's next child drive)
    └── Dodge red <leg>
        ├── Red in path <leg>?
        ├── Dodge <leg> (Selector: a lane, else a detour, else back out)
        │   ├── Lane <leg>
        │   │   ├── Side open <leg>?
        │   │   └── Lane dodge <leg>
        │   ├── Way round <leg>
        │   │   ├── Detour allowed <leg>?
        │   │   └── Detour <leg>
        │   └── Back out <leg>
        └── Turn back <leg>

    After the tree, in the runner's path to the wheels (never applied to STOP), each a
    limit on the command, all kept at once:
    Slow near red balls: a red ball near the path ahead caps the forward command, from
    where the drive's lag brings it down to the cap by a dodge's start (not on a route)
    Keep off red balls: no motion toward a red ball beside the body, with room for the
    drive's run-on
    Keep off the walls: no motion toward a near wall, with room for the run-on and k σ of
    the pose toward the wall (the basket wall lets Release in)

Progress lives on the blackboard (survey, plan, balls collected, turns made), so when the
safety guard halts the run and later lets it go, finished steps pass at once and the
mission resumes where it stopped.
"""

from __future__ import annotations

import py_trees
from py_trees.behaviours import Success
from py_trees.common import ParallelPolicy
from py_trees.composites import Parallel, Selector, Sequence
from py_trees.decorators import Inverter, Retry, SuccessIsRunning

from corral.behaviours.algorithms.routes import survey_routes
from corral.behaviours.align_goal import AlignToGoal, AtBasket
from corral.behaviours.avoid_red import avoid_red
from corral.behaviours.back_off import BackOff
from corral.behaviours.balls import ModelBalls
from corral.behaviours.filters import KeepOffRed, KeepOffWalls, SlowNearRed
from corral.behaviours.fix_pose import FixPose
from corral.behaviours.held import CheckPickup, WatchPickups
from corral.behaviours.localise import Localise
from corral.behaviours.plan import Plan, Survey
from corral.behaviours.progress import AllHeld, BallDone, BlueInView, Homeward
from corral.behaviours.release import CheckRelease, Release
from corral.behaviours.rotate import HOME, RotateRoughAngle
from corral.behaviours.route import FETCH as FETCH_LEG
from corral.behaviours.route import HOME as HOME_LEG
from corral.behaviours.route import FollowRoute, ProgressGuard
from corral.behaviours.safety import SafeToMove, Stop
from corral.behaviours.search import SearchBlue, SearchFromVantage, SearchGoal
from corral.behaviours.track_blue import TrackBlue
from corral.behaviours.unstick import Unstick
from corral.behaviours.view import ConfirmBalls
from corral.trees.runner import CommandFilter
from corral.trees.settings import Settings


def leg(leg: int | str, settings: Settings) -> list[py_trees.behaviour.Behaviour]:
    """The first children of a leg's approach: FixPose, Unstick, the progress guard, the route."""
    p = settings.behaviours
    tag = leg if isinstance(leg, str) else f"{leg + 1}"
    return [FixPose(p.fix_pose, p.arena, tag, p.drive.turn_rate(p.fix_pose.turn_speed)),
            Unstick(p.progress, tag=tag, index=leg if isinstance(leg, int) else None,
                    drive=p.drive, arena=p.arena, clear_m=p.avoid.keep_off_m),
            ProgressGuard(leg, p.route, p.arena, p.align, p.fetch),
            FollowRoute(leg, p.route, p.drive, p.arena, p.align, p.fetch, p.margins),
            avoid_red(p.avoid, p.drive, p.arena, corridor_m=p.track.corridor_m, tag=tag,
                      goal_reach_m=p.align.handoff_m if leg == HOME_LEG else None)]


def collect_ball(index: int, settings: Settings) -> py_trees.behaviour.Behaviour:
    """The subtree of one planned ball: done already, or turn toward it, then approach it."""
    parts, tag = settings.behaviours, f"{index + 1}"
    approach = Selector(f"Approach ball {tag}", memory=False, children=[
        *leg(index, settings),
        TrackBlue(index, parts.track, parts.drive, parts.arena, start=parts.arena.start,
                  margins=parts.margins, balls=parts.balls, intake=parts.intake),
        BackOff(index, parts.search, start=parts.arena.start),
        SearchBlue(index, parts.search, parts.drive, start=parts.arena.start)])
    return Selector(f"Ball {tag}", memory=False, children=[
        BallDone(index),
        Sequence(f"Collect ball {tag}", memory=True, children=[
            RotateRoughAngle(index, parts.rotate, parts.drive, parts.arena,
                             start=parts.arena.start),
            approach])])


def fetch_the_rest(settings: Settings) -> py_trees.behaviour.Behaviour:
    """Every ball held, or fetch the rest: a route to a missing one, else vantage points."""
    p, n = settings.behaviours, settings.planner.expected_blue
    *watch, avoid = leg(FETCH_LEG, settings)  # the vantage search drives its own routes
    seen = Sequence("A blue ball seen", memory=False, children=[BlueInView(), Selector(
        "Reach it", memory=False, children=[
            avoid, TrackBlue(n, p.track, p.drive, p.arena, start=p.arena.start,
                             margins=p.margins, balls=p.balls, intake=p.intake)])])
    fetch = Selector("Fetch the rest", memory=False, children=[
        *watch, seen, SearchFromVantage(p.fetch, p.route, p.drive, p.arena, p.margins)])
    return Selector("Every ball held", memory=False, children=[
        AllHeld(n), SuccessIsRunning("Until all held", fetch),
        Success("Go home without the rest")])


def create_mission_tree(settings: Settings) -> py_trees.behaviour.Behaviour:
    """The mission's tree, built from the settings (see the drawing above)."""
    parts = settings.behaviours
    safe = SafeToMove(parts.safety)
    guard = Sequence("Safety guard", memory=False, children=[
        Inverter("Unsafe?", safe), Stop("Stop", why=safe)])
    home = Selector("Approach the basket", memory=False, children=[
        AtBasket(), *leg(HOME_LEG, settings),
        AlignToGoal(parts.align, parts.drive, parts.arena),
        BackOff(None, parts.search, start=parts.arena.start,
                basket=parts.arena.basket),
        SearchGoal(parts.search, parts.drive, parts.route, parts.arena, parts.fetch.match_m,
                   basket=parts.arena.basket)])
    basket = (parts.arena.basket[0] + parts.align.handoff_m, 0.0)  # where the approach aims
    run = Sequence("Run", memory=True, children=[
        Sequence("Survey, then Plan", memory=True, children=[
            Survey(settings.survey), Plan(settings.planner, survey_routes(
                parts.arena, parts.route, parts.arena.start))]),
        *(step for i in range(settings.planner.expected_blue) for step in (
            collect_ball(i, settings),
            CheckPickup(parts.fetch, parts.memory, f"Check pick-up {i + 1}"))),
        Retry("Until none spilled", Sequence("Deliver", memory=True, children=[
            fetch_the_rest(settings), Homeward(),
            RotateRoughAngle(HOME, parts.rotate, parts.drive, parts.arena, basket=basket),
            home,
            Release(parts.release, parts.arena),
            CheckRelease(parts.release, parts.fetch, parts.memory, parts.arena)]),
            num_failures=parts.release.retries + 1)])
    safely = Selector("Safely", memory=False, children=[guard, run])
    return Parallel("Mission", policy=ParallelPolicy.SuccessOnSelected([safely],
                                                                        synchronise=False),
                    children=[ConfirmBalls(settings.confirm, parts.drive),
                              Localise(parts.localise, parts.arena, parts.drive),
                              ModelBalls(parts.balls, parts.memory, parts.localise, parts.arena,
                                         parts.intake, parts.drive, match_m=parts.fetch.match_m,
                                         ball_radius_m=settings.detector.ball_diameter_m / 2,
                                         expected=settings.planner.expected_blue),
                              WatchPickups(parts.fetch, parts.memory, parts.arena.start,
                                           settings.planner.expected_blue), safely])


def command_filters(settings: Settings) -> list[CommandFilter]:
    """What adjusts the tree's command on its way to the wheels, in order."""
    parts = settings.behaviours
    return [SlowNearRed(parts.avoid, parts.drive),
            KeepOffRed(parts.avoid, parts.arena, parts.drive),
            KeepOffWalls(parts.arena, parts.drive, parts.margins, parts.release)]
