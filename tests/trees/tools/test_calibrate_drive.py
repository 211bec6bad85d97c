"""corral calibrate-drive (trees/tools/calibrate_drive.py): grading the fit, and whole runs on
the simulated robot."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from corral.behaviours.algorithms.calibrate_drive import Mistake, fit_drive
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
from tests.synthetic import DRIVE_SPEEDS, drive_moves


def test_a_clean_fit_is_graded_well_on_every_axis(settings):
    moves, samples = drive_moves(DRIVE_SPEEDS, tau=0.2, dead=0.04, noise=0.3,
                               rng=np.random.default_rng(2))
    fit = fit_drive(moves, samples, rest_s=0.8)
    for axis in (fit.forward, fit.left, fit.turn):
        assert axis.r2 > 0.99
    assert fit.forward.rmse < 0.01 and fit.turn.rmse < 0.5  # m, deg
    assert poor_axes(fit, settings.calibrate_drive) == []


def test_a_stall_mid_move_is_refused_by_the_quality_thresholds(settings):
    moves, samples = drive_moves(DRIVE_SPEEDS, tau=0.2, dead=0.04, noise=0.3,
                               rng=np.random.default_rng(2), stall=(2, 0.6, 1.4))
    fit = fit_drive(moves, samples, rest_s=0.8)
    poor = poor_axes(fit, settings.calibrate_drive)
    assert len(poor) == 1 and poor[0].startswith("forward R² ")
    assert fit.left.r2 > 0.99 and fit.turn.r2 > 0.99  # the other axes stay good


def test_a_wrong_pose_mid_move_does_not_spoil_the_grade(settings):
    moves, samples = drive_moves(DRIVE_SPEEDS, tau=0.2, dead=0.04, noise=0.3,
                               rng=np.random.default_rng(2))
    middle = next(k for k, (t, _) in enumerate(samples) if t > moves[4].began + 0.5)
    samples[middle] = (samples[middle][0], Pose2(0.3, 1.2, 0.0))  # the wrong green pair
    fit = fit_drive(moves, samples, rest_s=0.8)
    assert poor_axes(fit, settings.calibrate_drive) == []


def test_the_wiring_lines_name_the_key_and_its_fix(settings):
    fmap = settings.myrio.frame
    (line,) = wiring_lines([Mistake("turn", "turn", -1)], fmap)
    assert line == ("turn: the robot turned clockwise for a counter-clockwise command; set "
                    f"myrio.frame.turn_sign: {-fmap.turn_sign}")
    (line,) = wiring_lines([Mistake("forward", "left", -1)], fmap)
    assert line.startswith("forward: the robot moved right for a forward command; ")
    assert f"myrio.frame.forward_index ({fmap.forward_index})" in line and "swap" in line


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
    assert "latency_s:" in out.read_text() and 0.0 <= drive.latency_s <= 0.3  # its dead time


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
