"""The embedded world: scenarios, physics events, the renderer, and driving over TCP."""

from __future__ import annotations

import dataclasses
import math

import cv2
import numpy as np
import pytest
import yaml

from corral.perception.geometry import Pose2, project, robot_to_camera
from corral.sim.camera import Gates
from corral.sim.render import Renderer, RenderNoise, SceneBall
from corral.sim.robot import SimulatedRobot
from corral.sim.scenario import (
    MIN_FROM_START_M,
    MIN_SPACING_M,
    Scenario,
    ScenarioBall,
    ScenarioError,
    generate,
    load_scenario,
    parse,
)
from corral.sim.world import World
from corral.transport.client import MyRioClient
from corral.transport.codec import MotionCommand
from tests.conftest import link_to

GOOD = {
    "name": "t", "arena": {"length_m": 5.0, "width_m": 3.0},
    "start": {"x_m": 0.45, "y_m": 0.0, "yaw_deg": 0.0},
    "goal": {"green": [[0.05, 0.30], [0.05, -0.30]]},
    "balls": [{"color": "blue", "x_m": 3.2, "y_m": 0.6}, {"color": "red", "x_m": 2.9, "y_m": 0.1}],
    "seed": 7,
}


def _with(path: str, value):
    data = yaml.safe_load(yaml.safe_dump(GOOD))
    keys = path.split(".")
    node = data
    for k in keys[:-1]:
        node = node[int(k)] if k.isdigit() else node[k]
    last = keys[-1]
    if value is KeyError:
        del node[last]
    elif last.isdigit():
        node[int(last)] = value
    else:
        node[last] = value
    return data


def test_good_scenario_parses():
    sc = parse(GOOD, "t.yaml")
    assert sc.start == (0.45, 0.0, 0.0) and len(sc.balls) == 2 and sc.seed == 7


@pytest.mark.parametrize(("path", "value", "message"), [
    ("balls.0.x_m", 5.2, r"balls\[0\]: \(5\.2, 0\.6\) is outside the 5\.0 × 3\.0 m arena"),
    ("balls.1", {"color": "red", "x_m": 3.23, "y_m": 0.61}, r"balls\[0\] and balls\[1\] overlap"),
    ("balls.1.color", "purple", r"balls\[1\]\.color: expected blue or red, got 'purple'"),
    ("balls.1.color", "green", r"green balls belong in goal\.green"),
    ("goal.green", [[0.05, 0.3]], r"goal\.green: expected two green balls"),
    ("arena.depth_m", 1.0, r"arena\.depth_m: unknown key"),
    ("seed", KeyError, r"t\.yaml\.seed: missing"),
    ("start.x_m", "near", r"start\.x_m: expected a number, got 'near'"),
    ("start.y_m", 2.0, r"start: \(0\.45, 2\.0\) is outside the arena"),
    ("arena.width_m", -3, r"arena: expected a positive size"),
])
def test_broken_scenarios_give_one_line(path, value, message):
    with pytest.raises(ScenarioError, match=message) as info:
        parse(_with(path, value), "t.yaml")
    assert "\n" not in str(info.value)


def test_scenario_file_errors(tmp_path):
    with pytest.raises(ScenarioError, match=r"nope\.yaml: cannot read"):
        load_scenario(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    with pytest.raises(ScenarioError, match=r"bad\.yaml: invalid YAML at line"):
        load_scenario(bad)


def test_generator_is_legal_over_1000_seeds():
    for seed in range(1000):
        sc = generate(seed)
        assert [b.color for b in sc.balls].count("blue") == 3
        assert [b.color for b in sc.balls].count("red") == 3
        pts = [(b.x, b.y) for b in sc.balls]
        for i, p in enumerate(pts):
            assert MIN_SPACING_M <= p[0] <= sc.length - MIN_SPACING_M
            assert abs(p[1]) <= sc.width / 2 - MIN_SPACING_M
            assert math.dist(p, sc.start[:2]) >= MIN_FROM_START_M
            assert all(math.dist(p, q) >= MIN_SPACING_M for q in pts[i + 1:])
        assert parse(yaml.safe_load(sc.to_yaml()), "gen") == sc
    assert generate(5) == generate(5) and generate(5) != generate(6)


def _world(settings, balls, start=(1.0, 0.0, 0.0)):
    sc = Scenario("t", 5.0, 3.0, start, ((0.05, 0.3), (0.05, -0.3)), tuple(balls), 1)
    return World(sc, settings.sim)


def _drive(world, cmd, seconds, dt=1 / 30):
    for _ in range(int(round(seconds / dt))):
        world.step(cmd, dt)


def test_driving_over_a_ball_with_the_module_down_picks_it_up(settings):
    w = _world(settings, [ScenarioBall("blue", 1.6, 0.02)])
    _drive(w, MotionCommand(forward=0.4), 3.0)
    assert w.balls[0].state == "carried" and not w.balls[0].touched
    assert [e.kind for e in w.events] == ["pickup"]


def test_with_the_module_up_the_ball_is_pushed_and_counted_as_touched(settings):
    w = _world(settings, [ScenarioBall("red", 1.6, 0.02)])
    _drive(w, MotionCommand(forward=0.4, lift=1.0), 3.0)
    assert w.balls[0].state == "floor" and w.red_touched == 1
    assert w.balls[0].x > 1.6 + 0.1  # pushed ahead
    assert [e.kind for e in w.events] == ["touch"]


def test_a_ball_beside_the_mouth_is_pushed_not_taken(settings):
    w = _world(settings, [ScenarioBall("red", 1.6, 0.14)])  # outside the opening
    _drive(w, MotionCommand(forward=0.4), 3.0)
    assert w.balls[0].state == "floor" and w.red_touched == 1
    front = w.pose[0] + settings.sim.body_length_m / 2
    assert w.balls[0].x >= front + 0.036 - 1e-9  # pushed ahead of the bumper


def test_a_wall_stops_the_body_and_counts_one_hit(settings):
    w = _world(settings, [], start=(4.3, 0.0, 0.0))
    _drive(w, MotionCommand(forward=0.5), 4.0)
    assert w.wall_hits == 1
    assert max(cx for cx, _ in w._corners(Pose2(*w.pose))) <= 5.0
    _drive(w, MotionCommand(forward=-0.5), 1.0)
    _drive(w, MotionCommand(forward=0.5), 3.0)
    assert w.wall_hits == 2


def test_release_at_the_basket_delivers(settings):
    w = _world(settings, [ScenarioBall("blue", 0.5, 0.0)], start=(0.9, 0.0, math.pi))
    _drive(w, MotionCommand(forward=0.4), 2.4)  # drive toward the basket over the ball
    assert w.balls[0].state == "carried"
    mouth_x, _ = w.mouth()
    assert mouth_x <= settings.sim.release_zone_m
    _drive(w, MotionCommand(lift=1.0, roller=1.0), 0.2)
    assert w.balls[0].state == "delivered" and w.events[-1].kind == "release"


def test_release_away_from_the_basket_drops_the_ball(settings):
    w = _world(settings, [ScenarioBall("blue", 2.0, 0.0)])
    _drive(w, MotionCommand(forward=0.4), 5.0)
    assert w.balls[0].state == "carried"
    _drive(w, MotionCommand(), 1.0)
    _drive(w, MotionCommand(lift=1.0, roller=1.0), 0.2)
    assert w.balls[0].state == "floor" and w.events[-1].kind == "drop"


def test_renderer_draws_a_ball_where_the_pinhole_model_says(settings):
    cam = settings.camera
    r = Renderer(cam.intrinsics, cam.mounting, (5.0, 3.0), 0.25, 0.036, 0.001,
                 RenderNoise(0.0, 0.0, 0.2, 1), seed=0)
    for bx, by in [(1.5, 0.0), (2.5, 0.6), (3.5, -0.8)]:
        color, depth = r.render((0.0, 0.0, 0.0), [SceneBall(bx, by, "blue")],
                                np.random.default_rng(0))
        centre_c = robot_to_camera(np.array([[bx, by, 0.036]]), cam.mounting)
        u, v = project(cam.intrinsics, centre_c)[0]
        hsv = cv2.cvtColor(color, cv2.COLOR_BGR2HSV)
        mask = cv2.inRange(hsv, (100, 126, 60), (121, 255, 255))
        m = cv2.moments(mask, binaryImage=True)
        cu, cv_ = m["m10"] / m["m00"], m["m01"] / m["m00"]
        assert math.hypot(cu - u, cv_ - v) < 1.5  # the disc is where the model puts it
        radius = math.sqrt(m["m00"] / math.pi)
        assert radius == pytest.approx(cam.fx * 0.036 / np.linalg.norm(centre_c), rel=0.15)
        # depth at the centre pixel is the ball's nearest surface
        ray = np.array([(u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0])
        surface_z = (np.linalg.norm(centre_c) - 0.036) / np.linalg.norm(ray)
        assert depth[int(round(v)), int(round(u))] * 0.001 == pytest.approx(surface_z, abs=0.01)


def _robot(settings, scenario=None, world="ideal"):
    """The simulated robot; the ideal one unless the test is about how a robot errs."""
    sc = scenario or Scenario("t", 5.0, 3.0, (1.0, 0.0, 0.0), ((0.05, 0.3), (0.05, -0.3)),
                              (ScenarioBall("blue", 3.0, 1.0),), 3)
    sim = dataclasses.replace(settings.sim, world=world)
    return SimulatedRobot(sc, sim, settings.camera, settings.myrio.frame,
                          Gates.of(settings.detector))


def test_scripted_drive_over_tcp_moves_the_robot_as_commanded(settings):
    robot = _robot(settings)
    s = settings.sim
    with MyRioClient(link_to(settings, robot.port)) as client:
        robot.connected()
        for _ in range(60):  # 2 s forward at half scale
            client.send(MotionCommand(forward=0.5))
            robot.advance()
        x_after = robot.world.pose[0]
        for _ in range(30):  # 1 s turning left at half scale
            client.send(MotionCommand(turn=0.5))
            robot.advance()
    tau, v, t = s.response_time_s, 0.5 * s.forward_full_mps, 2.0
    expected = v * (t - tau * (1 - math.exp(-t / tau)))
    assert x_after - 1.0 == pytest.approx(expected, rel=0.03)
    assert robot.world.pose[2] > math.radians(0.5 * s.turn_full_deg_s) * 0.8
    assert robot.endpoint.frames == 90 and robot.endpoint.missed == 0
    robot.close()


def test_lateral_command_moves_left(settings):
    robot = _robot(settings)
    with MyRioClient(link_to(settings, robot.port)) as client:
        robot.connected()
        for _ in range(30):
            client.send(MotionCommand(left=0.5))
            robot.advance()
    assert robot.world.pose[1] > 0.15 and abs(robot.world.pose[0] - 1.0) < 1e-9
    robot.close()


def test_the_last_command_holds_until_the_next_frame(settings):
    quick = dataclasses.replace(settings.sim, command_timeout_s=0.05, world="ideal")
    sc = generate(1)
    robot = SimulatedRobot(sc, quick, settings.camera, settings.myrio.frame,
                           Gates.of(settings.detector))
    with MyRioClient(link_to(settings, robot.port)) as client:
        robot.connected()
        client.send(MotionCommand(forward=0.5))
        robot.advance()
        moved = robot.world.pose[0]
        robot.advance()  # no frame this time: the forward command holds
    assert robot.world.command == MotionCommand(forward=0.5) and robot.endpoint.missed == 1
    assert robot.world.pose[0] > moved
    robot.close()


def _scripted_run(settings, seed):
    sc = dataclasses.replace(generate(seed), seed=seed)
    robot = _robot(settings, sc)
    script = [MotionCommand(forward=0.6)] * 90 + [MotionCommand(turn=0.4)] * 40 + [
        MotionCommand(forward=0.5, left=0.2)] * 100
    obs = []
    with MyRioClient(link_to(settings, robot.port)) as client:
        robot.connected()
        for cmd in script:
            client.send(cmd)
            robot.advance()
            obs.append(robot.observation())
    frame = robot.frame()
    robot.close()
    return robot.summary("scripted", len(script), "script done"), tuple(robot.world.pose), \
        obs, frame


def test_same_seed_same_run_to_the_bit(settings):
    a, b = _scripted_run(settings, 11), _scripted_run(settings, 11)
    assert a[0] == b[0] and a[1] == b[1] and a[2] == b[2]
    assert np.array_equal(a[3].color, b[3].color) and np.array_equal(a[3].depth, b[3].depth)


def test_the_simulated_myrio_watchdog_stops_the_wheels_when_the_pc_dies(settings):
    """The PC dies mid-drive (frames just stop, no closing STOP): the last command holds only
    until the watchdog (0.25 s of no frame), then the wheels are stopped, within 0.3 s of
    the last frame."""
    import socket

    from corral.transport.codec import STOP, encode
    robot = _robot(settings)
    fmap = settings.myrio.frame
    pc = socket.create_connection(("127.0.0.1", robot.port), timeout=10)
    pc.sendall(encode(STOP, fmap))  # every connection opens with STOP
    robot.connected()
    for _ in range(30):  # a second at full speed ahead
        pc.sendall(encode(MotionCommand(forward=1.0), fmap))
        robot.advance()
    last_frame = robot.world.time - robot.dt  # the step that took the last frame began here
    pc.close()  # the PC dies
    stopped_at = None
    for _ in range(20):
        robot.advance()
        if stopped_at is None and robot.world.command == STOP:
            stopped_at = robot.world.time - robot.dt
    assert settings.sim.myrio_watchdog_s == 0.25
    assert stopped_at is not None and stopped_at - last_frame <= 0.3
    assert stopped_at - last_frame >= 0.25 - 1e-9  # it held the last command until then
    assert robot.world.vel[0] < 0.2 * settings.sim.forward_full_mps  # the wheels run down
    robot.close()


def test_a_mission_out_of_time_ends_with_its_reason(settings):
    """The world ends a run at sim.time_limit_s and says so in the summary."""
    import dataclasses

    from corral.sim.scenario import generate
    from corral.trees.run.simulate import simulate
    short = dataclasses.replace(settings, sim=dataclasses.replace(
        settings.sim, perception="model", time_limit_s=3.0))
    summary = simulate(short, generate(2)).summary
    assert not summary["success"] and summary["reason"] == "time limit of 3 s reached"
