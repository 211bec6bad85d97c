"""The ball model (ModelBalls) in the mission's behaviours, against the simulator's world:
its balls, its contacts, its mouth. The body brushes a ball; a push ends with the ball
beside the mouth; a blind push meets a ball drifting sideways; a route and a search keep
off a blue ball."""

from __future__ import annotations

import dataclasses
import math

import py_trees
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.algorithms.balls import IN
from corral.behaviours.base import MissionBehaviour
from corral.behaviours.search import SearchFromVantage
from corral.behaviours.track_blue import TrackBlue
from corral.perception.geometry import Pose2
from tests.behaviour_harness import Board, model_balls
from tests.sim_wheels import seen, sim_arena


class Ahead(MissionBehaviour):
    """The seam: a behaviour that only drives ahead (as any leg would past a ball)."""

    def update(self) -> Status:
        self.drive(forward=1.0)
        return Status.RUNNING


def modelled(settings, *behaviours) -> py_trees.composites.Sequence:
    """The ball model, then the behaviours, each tick (as the mission's Parallel ticks them)."""
    model = model_balls(settings)
    return py_trees.composites.Sequence("t", memory=False, children=[model, *behaviours])


def run(board: Board, world, tree, seconds: float, until=None) -> None:
    """Ticks ``tree`` on the world: the camera sees the world's balls, the pose is its own."""
    frame = 0
    while board.now < seconds and not (until is not None and until()):
        board.set(K.OBSERVATION, seen(world, board.now, frame))
        frame += 1
        board.tick(tree)


def test_a_brushed_ball_is_marked_moved_and_found_where_it_rolled(settings):
    """Driving past a blue ball just wide of the mouth, the body's corner knocks it aside
    (the world's contact; it rolls on at twice the push, on a floor as measured). The model,
    which saw it before it left the view, marks it moved and has it where the world's ball
    came to rest."""
    world = sim_arena(settings, (("blue", 1.6, 0.17),), roll=2.0,
                      roll_time_s=settings.behaviours.balls.roll_time_s)
    board = Board(wheels=world)
    tree = modelled(settings, Ahead("ahead"))
    run(board, world, tree, 2.6)
    run(board, world, tree.children[0], 3.6)  # stopped: the ball rolls to rest behind
    ball = world.balls[0]
    assert ball.touched and math.dist((ball.x, ball.y), (1.6, 0.17)) > 0.05
    (est,) = [e for e in board.get(K.BALLS) if e.colour == "blue"]
    assert est.moved_at is not None and est.state != IN
    assert math.dist(est.stop(), (ball.x, ball.y)) < 0.08, (est.stop(), (ball.x, ball.y))


def drifting(settings, vy: float, **track):
    """A ball 0.62 m ahead drifting sideways at ``vy`` (a slow floor: it hardly slows), and
    TrackBlue with these track settings, over the ball model."""
    b = settings.behaviours
    world = sim_arena(settings, (("blue", 0.45 + 0.62, 0.0),))
    world.ROLL_TIME_S = 5.0
    world.balls[0].vy = vy
    balls = dataclasses.replace(b.balls, roll_time_s=world.ROLL_TIME_S)
    board = Board(wheels=world)
    board.plan(targets=((0.62, 0.0),))
    tb = TrackBlue(0, dataclasses.replace(b.track, **track), b.drive, b.arena,
                   start=Pose2(0.45, 0, 0), margins=b.margins, balls=balls)
    model = model_balls(settings, balls)
    return world, board, tb, py_trees.composites.Sequence("t", memory=False,
                                                          children=[model, tb])


def test_a_push_that_ends_with_the_ball_beside_the_mouth_is_not_counted_held(settings):
    """A push that cannot strafe (no sideways command) meets a ball drifting off to the left:
    the world's ball ends beside the mouth, and the model, having seen it drift, says so: the
    push ends with nothing held and the stage not done."""
    world, board, tb, tree = drifting(settings, 0.25, max_lateral=0.0, band_near_m=0.5,
                                      line_up_band_m=0.5)
    run(board, world, tree, 3.0, until=lambda: tb.repushed > 0)
    assert tb.repushed == 1
    assert tb.feedback_message.startswith("the push ended with the ball not in")
    assert world.balls[0].state == "floor"
    assert board.get(K.HELD) == () and board.get(K.COLLECTED) == 0
    (est,) = [e for e in board.get(K.BALLS) if e.colour == "blue"]
    assert est.state != IN
    aside = Pose2(*world.pose).relative(est.xy)[1]
    assert abs(aside) > settings.behaviours.arena.mouth_half_width_m


def test_a_blind_push_strafes_onto_a_ball_that_drifts_sideways(settings):
    """The ball drifts 0.15 m/s to the left as the push begins: out of view, the push strafes
    by where the model says the ball will be when the mouth meets it, and the world's
    mouth takes it in (held, and sure by the model)."""
    world, board, tb, tree = drifting(settings, 0.15)
    run(board, world, tree, 3.0, until=lambda: board.get(K.COLLECTED) > 0)
    assert world.balls[0].state == "carried"
    (held,) = board.get(K.HELD)
    assert held.sure


def test_once_the_models_ball_is_in_the_push_dead_reckons_it_from_there(settings):
    """The push strafes left onto a drifting ball by the model's account, and the world's
    mouth takes it in. For the rest of the push (``push_past_m`` past the roller) the ball
    is dead-reckoned on from where the model had it, each tick by that tick's motion: just
    after, it is where the world's ball was as the mouth took it (not set back by the
    whole push's travel) at the roller, and the push drives on without creeping."""
    b = settings.behaviours
    world, board, tb, tree = drifting(settings, 0.15)
    frame, reckoned, last_floor = 0, None, None
    while board.now < 3.0 and board.get(K.COLLECTED) == 0:
        board.set(K.OBSERVATION, seen(world, board.now, frame))
        frame += 1
        if world.balls[0].state == "floor":
            last_floor = Pose2(*world.pose).relative((world.balls[0].x, world.balls[0].y))
        model_in = any(e.state == IN for e in board.get(K.BALLS))
        _, cmd = board.tick(tree)
        if model_in and tb.push_until is not None:
            reckoned = reckoned or tb.pushed  # the first tick after the model's "in"
            assert cmd.forward == b.track.push_speed  # no creep
    assert world.balls[0].state == "carried" and board.get(K.COLLECTED) == 1
    assert reckoned is not None and last_floor is not None
    assert abs(reckoned[0] - last_floor[0]) < 0.05, (reckoned, last_floor)  # at the roller
    assert abs(reckoned[1]) <= b.arena.mouth_half_width_m  # across it, inside the mouth


def test_a_vantage_search_keeps_off_a_blue_ball_on_its_way(settings):
    """Fetching, the way to the first vantage point passes a blue ball the model holds: the
    route goes round it, and the world's ball is never touched nor taken in."""
    b = settings.behaviours
    world = sim_arena(settings, (("blue", 1.05, 0.0),))
    board = Board(wheels=world)
    fetch = dataclasses.replace(b.fetch, vantage=((1.8, 0.0),), look_deg=10.0)
    search = SearchFromVantage(fetch, b.route, b.drive, b.arena, b.margins)
    model = model_balls(settings)
    run(board, world, model, 0.3)  # seen first, standing still
    tree = py_trees.composites.Sequence("t", memory=False, children=[model, search])
    run(board, world, tree, 12.0, until=lambda: search.status == Status.FAILURE)
    ball = world.balls[0]  # where it lay: not pushed, and not taken in by the mouth either
    assert not ball.touched and ball.state == "floor" and math.dist((ball.x, ball.y),
                                                                    (1.05, 0.0)) < 1e-9
    assert math.dist(world.pose[:2], (1.8, 0.0)) < 0.3


def test_a_route_keeps_off_a_blue_ball_it_is_not_going_for(settings):
    """Fetching a ball beyond another (both the world's), the route goes round the nearer
    one, which the model holds: it is never touched, and the leg reaches the far one."""
    from corral.behaviours.route import FETCH, FollowRoute
    b = settings.behaviours
    world = sim_arena(settings, (("blue", 1.5, 0.0), ("blue", 2.7, 0.0)))
    board = Board(wheels=world)
    board.set(K.MISSING, ((2.7, 0.0),))
    model = model_balls(settings)
    run(board, world, model, 0.3)  # both seen first, standing still
    leg = FollowRoute(FETCH, b.route, b.drive, b.arena, b.align, b.fetch, b.margins)
    tree = py_trees.composites.Sequence("t", memory=False, children=[model, leg])
    run(board, world, tree, 15.0, until=lambda: leg.status == Status.FAILURE)
    assert leg.status == Status.FAILURE, leg.feedback_message  # handed over: there
    assert board.get(K.ROUTE).replans >= 1  # it did plan a route (round the nearer ball)
    near = world.balls[0]  # where it lay, untouched, and not taken in on the way either
    assert not near.touched and near.state == "floor" and math.dist((near.x, near.y),
                                                                    (1.5, 0.0)) < 1e-9
    assert math.dist(world.pose[:2], (2.7, 0.0)) <= b.route.fetch_approach_m + 0.15


def test_a_pick_up_the_model_is_sure_of_is_driven_on_without_a_look(settings):
    """A still ball 0.62 m ahead, 3 cm off the middle: the push takes it in (the world's
    mouth), the model has it inside the mouth by its σ, so the pick-up is sure; Check
    pick-up then passes in the tick the push ends, and the next leg drives on at once, the
    body never backing off to look."""
    from corral.behaviours.held import CheckPickup
    b = settings.behaviours
    world = sim_arena(settings, (("blue", 0.45 + 0.62, 0.03),))
    board = Board(wheels=world)
    board.plan(targets=((0.62, 0.03),))
    tb = TrackBlue(0, b.track, b.drive, b.arena, start=Pose2(0.45, 0, 0), margins=b.margins,
                   balls=b.balls)
    check = CheckPickup(b.fetch, b.memory, "Check pick-up 1")
    steps = py_trees.composites.Sequence("steps", memory=True,
                                         children=[tb, check, Ahead("next leg")])
    tree = modelled(settings, steps)
    commands = []
    frame = 0
    while board.now < 4.0 and check.status != Status.SUCCESS:
        board.set(K.OBSERVATION, seen(world, board.now, frame))
        frame += 1
        commands.append(board.tick(tree)[1])
    assert world.balls[0].state == "carried"  # the world's mouth took it in
    (held,) = board.get(K.HELD)
    assert held.sure  # by the model: no look needed
    assert check.feedback_message == "every pick-up seen"
    assert commands[-1].forward == 1.0  # the next leg drove in the same tick
    assert all(c.forward >= 0.0 for c in commands)  # never backed off to look


def test_a_pose_fix_leaves_a_red_ball_the_survey_placed_where_the_world_has_it(settings):
    """A red ball behind the body, out of view, is in the model from the survey's place (the
    landmark). A landmark fix then corrects the pose by 0.3 m: the balls the erring pose had
    just placed move with it, but this one was placed by the survey from the known start,
    so it stays where the world's red ball is (moved, it would leave a phantom red ball
    where the survey's place is filled in again)."""
    from corral.perception.observation import Observation
    world = sim_arena(settings, (("red", 1.0, 1.0),), start=(2.0, 0.0, 0.0))
    board = Board(wheels=world)
    board.set(K.SURVEY, Observation(0.0, (), (), ()))  # the survey, at the start
    board.set(K.LANDMARKS, (("red", 1.0, 1.0),))
    model = model_balls(settings)
    board.now = 5.0
    run(board, world, model, 5.2)  # filled from the survey: behind the body, not in view
    board.set(K.POSE_FIX, (Pose2(2.0, 0.3, 0.0), Pose2(*world.pose)))  # the fix
    board.set(K.OBSERVATION, seen(world, board.now, 99))
    board.tick(model)
    reds = [e.xy for e in board.get(K.BALLS) if e.colour == "red"]
    truth = (world.balls[0].x, world.balls[0].y)
    assert len(reds) == 1 and math.dist(reds[0], truth) < 0.02, (reds, truth)  # no phantom
