"""corral calibrate-drive: the scripted moves, the pure fit, and the whole run on the
simulated robot against its drawn drive."""

from __future__ import annotations

import math
import subprocess

import numpy as np
import pytest
from py_trees.common import Status

from corral.behaviours import blackboard as K
from corral.behaviours.algorithms.calibrate_drive import (
    Mistake,
    Move,
    dead_band,
    displacement,
    fit_drive,
    wiring_mistakes,
)
from corral.behaviours.calibrate_drive import (
    MoveDone,
    ReturnToStart,
    SeeGreens,
    TimedMove,
    basket_pose,
)
from corral.perception.geometry import Pose2
from corral.sim.scenario import EVALUATION_SEEDS
from corral.trees.settings import load_settings
from corral.trees.tools.calibrate_drive import (
    CalibrateDriveError,
    poor_axes,
    run_in_sim,
    sim_scenario,
    sim_truth,
    wiring_lines,
)
from tests.command import CORRAL


def synthetic(speeds, tau, dead, noise, rng, dt=1 / 30, mix=None, stall=None):
    """Moves and poses of a first-order drive with ``speeds`` (forward m/s, left m/s, turn
    rad/s at full scale), time constant ``tau`` and dead time ``dead``, seen with noise.

    ``mix[i][j]``: the share of a command on axis i that drives axis j (the identity by
    default: a miswired frame or a misaligned roller otherwise). ``stall``: (move, from, to)
    seconds into that move during which the wheels do not turn."""
    mix = np.eye(3) if mix is None else np.array(mix, dtype=float)
    moves, samples = [], []
    t, pose, vel = 0.0, Pose2(1.6, 0.0, math.pi), np.zeros(3)
    plan = [(axis, sign * c) for axis in ("forward", "left", "turn") for c in (0.3, 0.6)
            for sign in (1, -1)]
    for k, (axis, command) in enumerate(plan):
        hold = 0.6 / abs(command)
        began, stopped, settled = t + 1.0, t + 1.0 + hold, t + 1.0 + hold + 1.6
        moves.append(Move(f"m{k}", axis, command, began, stopped, settled))
        while t < settled:
            on = began + dead <= t < stopped + dead
            if stall is not None and stall[0] == k and stall[1] <= t - began < stall[2]:
                on = False
            target = np.zeros(3)
            target["forward left turn".split().index(axis)] = command if on else 0.0
            vel += (1 - math.exp(-dt / tau)) * (target @ mix * np.array(speeds) - vel)
            pose = pose.compose(Pose2(vel[0] * dt, vel[1] * dt, vel[2] * dt))
            t += dt
            seen = Pose2(*(np.array(pose) + rng.normal(0.0, noise, 3) * (0.01, 0.01, 0.005)))
            samples.append((t, seen))
    return moves, samples


def test_the_fit_recovers_a_known_drive():
    rng = np.random.default_rng(1)
    speeds = (0.43, 0.57, math.radians(104.0))
    moves, samples = synthetic(speeds, tau=0.2, dead=0.04, noise=0.3, rng=rng)
    fit = fit_drive(moves, samples, rest_s=0.8)
    assert fit.forward.speed == pytest.approx(0.43, rel=0.01)
    assert fit.left.speed == pytest.approx(0.57, rel=0.01)
    assert fit.turn.speed == pytest.approx(104.0, rel=0.01)
    assert fit.response_time_s == pytest.approx(0.2, rel=0.1)
    assert fit.dead_time_s == pytest.approx(0.04, abs=0.02)
    assert fit.forward.uncertainty < 0.01 and not fit.skipped


SPEEDS = (0.43, 0.57, math.radians(104.0))
FULL = {"forward": 0.43, "left": 0.57, "turn": math.radians(104.0)}


def test_a_clean_fit_is_graded_well_on_every_axis(settings):
    moves, samples = synthetic(SPEEDS, tau=0.2, dead=0.04, noise=0.3,
                               rng=np.random.default_rng(2))
    fit = fit_drive(moves, samples, rest_s=0.8)
    for axis in (fit.forward, fit.left, fit.turn):
        assert axis.r2 > 0.99
    assert fit.forward.rmse < 0.01 and fit.turn.rmse < 0.5  # m, deg
    assert poor_axes(fit, settings.calibrate_drive) == []


def test_a_stall_mid_move_is_refused_by_the_quality_thresholds(settings):
    moves, samples = synthetic(SPEEDS, tau=0.2, dead=0.04, noise=0.3,
                               rng=np.random.default_rng(2), stall=(2, 0.6, 1.4))
    fit = fit_drive(moves, samples, rest_s=0.8)
    poor = poor_axes(fit, settings.calibrate_drive)
    assert len(poor) == 1 and poor[0].startswith("forward R² ")
    assert fit.left.r2 > 0.99 and fit.turn.r2 > 0.99  # the other axes stay good


def test_a_wrong_pose_mid_move_does_not_spoil_the_grade(settings):
    moves, samples = synthetic(SPEEDS, tau=0.2, dead=0.04, noise=0.3,
                               rng=np.random.default_rng(2))
    middle = next(k for k, (t, _) in enumerate(samples) if t > moves[4].began + 0.5)
    samples[middle] = (samples[middle][0], Pose2(0.3, 1.2, 0.0))  # the wrong green pair
    fit = fit_drive(moves, samples, rest_s=0.8)
    assert poor_axes(fit, settings.calibrate_drive) == []


def test_the_dead_time_is_never_negative_and_says_what_it_was():
    moves, samples = synthetic(SPEEDS, tau=0.2, dead=0.0, noise=0.1,
                               rng=np.random.default_rng(3))
    fit = fit_drive(moves, samples, rest_s=0.8)
    early = [(t - 0.06, p) for t, p in samples]  # stamps 60 ms early: motion before command
    shifted = fit_drive(moves, early, rest_s=0.8)
    assert shifted.dead_time_s == 0.0
    assert shifted.raw_dead_time_s == pytest.approx(fit.raw_dead_time_s - 0.06, abs=0.011)
    assert shifted.raw_dead_time_s < 0


def test_a_forward_command_that_drifts_sideways_shows_in_the_coupling():
    mix = [[1.0, 0.06, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    moves, samples = synthetic(SPEEDS, tau=0.2, dead=0.04, noise=0.1,
                               rng=np.random.default_rng(4), mix=mix)
    fit = fit_drive(moves, samples, rest_s=0.8)
    # the sideways drift, as a share of what the same command sideways would give
    assert fit.coupling[0][1] == pytest.approx(0.06, abs=0.01)
    assert fit.coupling[0][0] == pytest.approx(1.0, abs=0.02)
    assert abs(fit.coupling[1][0]) < 0.01 and abs(fit.coupling[2][1]) < 0.01


@pytest.mark.parametrize(("mix", "mistakes"), [
    ([[-1, 0, 0], [0, 1, 0], [0, 0, 1]], [Mistake("forward", "forward", -1)]),
    ([[1, 0, 0], [0, -1, 0], [0, 0, 1]], [Mistake("left", "left", -1)]),
    ([[1, 0, 0], [0, 1, 0], [0, 0, -1]], [Mistake("turn", "turn", -1)]),
    ([[0, 1, 0], [1, 0, 0], [0, 0, 1]], [Mistake("forward", "left", 1),
                                         Mistake("left", "forward", 1)]),
    ([[0, 0, 0], [0, 1, 0], [0, 0, 1]], [Mistake("forward", "none", 0)]),
    (None, []),
])
def test_wiring_mistakes_name_the_axis_and_where_it_went(mix, mistakes):
    moves, samples = synthetic(SPEEDS, tau=0.2, dead=0.04, noise=0.3,
                               rng=np.random.default_rng(5), mix=mix)
    probes = [m for m in moves if abs(m.command) == 0.3]
    assert wiring_mistakes(probes, samples, 0.8, FULL) == mistakes


def test_the_wiring_lines_name_the_key_and_its_fix(settings):
    fmap = settings.myrio.frame
    (line,) = wiring_lines([Mistake("turn", "turn", -1)], fmap)
    assert line == ("turn: the robot turned clockwise for a counter-clockwise command; set "
                    f"myrio.frame.turn_sign: {-fmap.turn_sign}")
    (line,) = wiring_lines([Mistake("forward", "left", -1)], fmap)
    assert line.startswith("forward: the robot moved right for a forward command; ")
    assert f"myrio.frame.forward_index ({fmap.forward_index})" in line and "swap" in line


def test_the_dead_band_is_the_command_below_which_the_ramp_did_not_move():
    command = np.linspace(0.0, 0.2, 201)  # 0.2 over 4 s at 0.5 m/s: 5 m per unit command²
    travel = np.where(command > 0.06, 5.0 * (command ** 2 - 0.06 ** 2), 0.0)
    travel += np.random.default_rng(0).normal(0.0, 0.001, travel.shape)
    assert dead_band(command, travel, 0.005, 5.0) == pytest.approx(0.06, abs=0.005)
    assert dead_band(command, np.zeros_like(command), 0.005, 5.0) is None


def test_displacement_is_measured_in_the_axes_the_move_began_in():
    before = Pose2(1.6, 0.0, math.pi)
    after = before.compose(Pose2(0.2, -0.05, 0.1))
    assert displacement(before, after, "forward") == pytest.approx(0.2)
    assert displacement(before, after, "left") == pytest.approx(-0.05)
    assert displacement(before, after, "turn") == pytest.approx(0.1)


def test_timed_move_holds_then_stops_then_records(settings, board):
    move = TimedMove("left at 0.30", "left", 0.3, hold_s=0.5, settle_s=0.3)
    commands = []
    status = Status.RUNNING
    while status == Status.RUNNING:
        status, cmd = board.tick(move)
        commands.append(cmd.left)
    held = [c for c in commands if c == 0.3]
    assert 0.5 <= len(held) * board.dt <= 0.5 + board.dt + 1e-9 and commands[-1] == 0.0
    (recorded,) = board.get(K.DRIVE_MOVES)
    assert recorded.axis == "left"
    assert recorded.hold_s == pytest.approx(len(held) * board.dt)  # as held, tick by tick
    assert board.tick(MoveDone("left at 0.30"))[0] == Status.SUCCESS
    assert board.tick(MoveDone("right at 0.30"))[0] == Status.FAILURE


def test_once_the_moves_have_begun_the_green_balls_are_not_asked_for_again(board):
    """After the safety guard held the robot mid-probe (a turn may leave one green ball out
    of view), the moves go on: only the very start needs both green balls at once."""
    from corral.behaviours.calibrate_drive import MovesBegun
    assert board.tick(MovesBegun())[0] == Status.FAILURE
    board.set(K.DRIVE_MOVES, [Move("probe turn left at 0.30", "turn", 0.3, 1.0, 1.5, 3.0,
                                   kind="probe")])
    assert board.tick(MovesBegun())[0] == Status.SUCCESS


def test_see_greens_waits_then_fails_without_them(settings, board):
    see = SeeGreens(settings.behaviours.arena, wait_s=0.2)
    board.set(K.RAW_OBSERVATION, None)
    status = board.tick(see)[0]
    while status == Status.RUNNING:
        status = board.tick(see)[0]
    assert status == Status.FAILURE and board.now >= 0.2


def test_basket_pose_takes_the_pair_at_the_basket_s_spacing(settings):
    from corral.perception.geometry import to_frame
    from corral.perception.observation import Ball, Observation
    arena = settings.behaviours.arena
    pose = Pose2(1.6, 0.1, math.pi - 0.05)
    greens = [to_frame((arena.green_x_m, side * arena.green_half_spacing_m), pose.xy, pose.yaw)
              for side in (1, -1)]
    over_the_wall = (2.4, 0.1)  # a green thing beyond the basket wall
    balls = tuple(Ball(x, y, math.hypot(x, y), 10.0) for x, y in [*greens, over_the_wall])
    found = basket_pose(Observation(0.0, (), (), balls), arena)
    assert found == pytest.approx(pose, abs=1e-9)


def test_return_to_start_refuses_to_chase_a_pose_far_from_the_start(settings, board):
    back = ReturnToStart("Back", settings.behaviours.drive)
    start = [(k / 30, Pose2(1.6, 0.0, math.pi)) for k in range(15)]
    board.set(K.DRIVE_POSES, start + [(board.now, Pose2(1.6, 0.1, math.pi))] * 8)
    status, cmd = board.tick(back)
    # 10 cm toward world +y, facing world -x: the start lies to the robot's left
    assert status == Status.RUNNING and cmd.left > 0 and cmd.forward == cmd.turn == 0.0
    board.set(K.DRIVE_POSES, start + [(board.now + k / 30, Pose2(0.5, 1.0, math.pi))
                                      for k in range(9)])
    assert board.tick(back)[0] == Status.FAILURE  # 1.5 m off: a wrong pose, not a drift


@pytest.mark.parametrize(("miswiring", "says"), [
    ("forward_sign", ["forward: the robot drove backward for a forward command; set "
                      "myrio.frame.forward_sign: -1"]),
    ("left_sign", ["left: the robot moved right for a leftward command; set "
                   "myrio.frame.left_sign: 1"]),
    ("turn_sign", ["turn: the robot turned clockwise for a counter-clockwise command; set "
                   "myrio.frame.turn_sign: 1"]),
    ("forward_left", ["forward: the robot moved right", "left: the robot drove backward"]),
    ("left_turn", ["left: the robot turned counter-clockwise for a leftward command; "
                   "myrio.frame.left_index (0) and myrio.frame.turn_index (4) look swapped",
                   "turn: the robot moved left for a counter-clockwise command; "
                   "myrio.frame.turn_index (4) and myrio.frame.left_index (0) look swapped"]),
    ("forward_turn", ["forward: the robot turned clockwise", "turn: the robot drove backward"]),
])
def test_calibrate_drive_sim_catches_a_miswired_robot(settings, miswiring, says):
    """A reversed sign or two swapped indices: one line per axis naming the fix, no fit."""
    import dataclasses
    wrong = dataclasses.replace(settings, sim=dataclasses.replace(
        settings.sim, world="realistic", perception="model", miswiring=miswiring))
    with pytest.raises(CalibrateDriveError) as err:
        run_in_sim(wrong, 3)
    lines = str(err.value).removeprefix("calibrate-drive: ").splitlines()
    assert len(lines) == len(says)
    for line, start in zip(lines, says, strict=True):
        assert line.startswith(start)
    assert lines[-1].endswith("; nothing written")


def test_calibrate_drive_sim_refuses_moves_that_reach_the_time_limit(settings):
    import dataclasses
    short = dataclasses.replace(settings, sim=dataclasses.replace(settings.sim,
                                                                 perception="model"),
                                calibrate_drive=dataclasses.replace(settings.calibrate_drive,
                                                                    sim_limit_s=20.0))
    with pytest.raises(CalibrateDriveError, match="did not finish within 20 s .*nothing written"):
        run_in_sim(short, 3)


def test_calibrate_drive_sim_measures_the_dead_band_and_grades_the_fit(settings):
    import dataclasses
    harsh = dataclasses.replace(settings, sim=dataclasses.replace(
        settings.sim, world="harsh", perception="model"))
    test = run_in_sim(harsh, 3)
    assert test.fit.dead_band == pytest.approx(settings.sim.worlds.harsh.dead_band, abs=0.015)
    assert poor_axes(test.fit, settings.calibrate_drive) == []
    assert min(a.r2 for a in (test.fit.forward, test.fit.left, test.fit.turn)) > 0.9
    assert test.fit.dead_time_s >= 0.0


@pytest.mark.parametrize("seed", [3, 8])
def test_calibrate_drive_sim_measures_the_drawn_drive(settings, seed):
    """The issue's goal on two tuning arenas (model perception for speed): the speeds and
    the turn rate within 3 % of the run's drawn truth, the robot within 0.6 m of its start."""
    import dataclasses
    model = dataclasses.replace(settings, sim=dataclasses.replace(
        settings.sim, world="realistic", perception="model"))
    test = run_in_sim(model, seed)
    truth = test.truth
    assert truth == sim_truth(model, sim_scenario(model, seed))
    assert test.fit.forward.speed == pytest.approx(truth.forward_full_mps, rel=0.03)
    assert test.fit.left.speed == pytest.approx(truth.lateral_full_mps, rel=0.03)
    assert test.fit.turn.speed == pytest.approx(truth.turn_full_deg_s, rel=0.03)
    assert test.true_farthest_m <= 0.6


def test_the_cli_writes_an_overlay_corral_loads(tmp_path):
    out = tmp_path / "drive.yaml"
    proc = subprocess.run([*CORRAL, "calibrate-drive", "--sim",
                           "--seed", "4", "--perception", "model", "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "forward at full scale" in proc.stdout and "true" in proc.stdout
    drive = load_settings(out).behaviours.drive
    assert drive != load_settings().behaviours.drive
    assert 0.3 < drive.forward_full_mps < 0.7


SPENT = EVALUATION_SEEDS[0].start + 400  # a spent evaluation arena: refused


@pytest.mark.parametrize(("args", "message"), [
    (["--sim", "--out", "/no/such/folder/x.yaml"], "--out /no/such/folder/x.yaml: no such folder"),
    (["--sim", "--seed", str(SPENT)], f"seed {SPENT}: an evaluation arena"),
])
def test_calibrate_drive_mistakes_are_one_line(args, message):
    proc = subprocess.run([*CORRAL, "calibrate-drive", *args],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode != 0 and "Traceback" not in proc.stderr
    assert message in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def test_on_the_robot_without_the_green_balls_it_stops_and_writes_nothing(settings, tmp_path):
    """The robot's path (the camera feed, RobotLoop with the calibration's tree, the myRIO
    client): a short recording of the arena from the start, facing away from the basket,
    shows no green balls; the robot never moves (only STOP reaches the wire), the
    calibration ends in one line, and nothing is written."""
    import socket
    import threading

    from corral.perception.recording import write_db3
    from corral.transport.codec import STOP, decode, recv_frame
    from tests.synthetic import frames, spec

    recording = tmp_path / "start.db3"
    write_db3(recording, frames(settings, False), spec(settings, False, "bgr8"))
    got: list[bytes] = []
    with socket.create_server(("127.0.0.1", 0)) as listener:
        def read() -> None:
            conn, _ = listener.accept()
            with conn:
                while (data := recv_frame(conn)) is not None:
                    got.append(data)
        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        out = tmp_path / "drive.yaml"
        proc = subprocess.run([*CORRAL, "calibrate-drive", "--camera",
                               str(recording), "--myrio",
                               f"127.0.0.1:{listener.getsockname()[1]}", "--out", str(out)],
                              capture_output=True, text=True, timeout=120, stdin=subprocess.DEVNULL)
        reader.join(30)
    assert proc.returncode != 0 and len(proc.stderr.strip().splitlines()) == 1
    assert "the robot was stopped" in proc.stderr and "nothing" in proc.stderr
    assert got and all(decode(d, settings.myrio.frame) == STOP for d in got)
    assert not out.exists()
