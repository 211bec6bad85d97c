"""ConfirmBalls (behaviours/view.py) and the ball model's red balls (behaviours/balls.py)
alone, against a blackboard the test writes."""

from __future__ import annotations

import math

import pytest

from corral.behaviours import blackboard as K
from corral.behaviours.balls import ModelBalls
from corral.perception.geometry import to_frame
from corral.perception.observation import Observation
from corral.transport.codec import MotionCommand
from tests.behaviour_harness import Board, balls, model_balls


def test_confirm_balls_moves_a_late_frame_by_the_motion_since_its_capture(settings):
    """Driving ahead at 0.5 m/s, a frame captured 0.1 s ago shows a ball about 5 cm farther
    than it now is; ConfirmBalls hands it out where it stands now."""
    from corral.behaviours.view import ConfirmBalls
    board = Board()
    confirm = ConfirmBalls(settings.confirm, settings.behaviours.drive)
    board.set(K.RAW_OBSERVATION, None)
    board.set(K.SENT, MotionCommand(forward=1.0))
    for _ in range(30):  # a second at full speed: the wheels are up to speed
        board.tick(confirm)
        board.set(K.SENT, MotionCommand(forward=1.0))
    seen = []
    for k in range(3):  # the same ball, each frame captured 0.1 s before it arrives
        truth_at_capture = 2.0 + 0.5 * 0.1
        board.set(K.RAW_OBSERVATION, Observation(board.now - 0.1, balls(
            [(truth_at_capture, 0.0)]), frame=k, received=board.now))
        board.tick(confirm)
        board.set(K.SENT, MotionCommand(forward=1.0))
        obs = board.get(K.OBSERVATION)
        seen += [b.x for b in obs.blue]
    assert seen and all(x == pytest.approx(2.0, abs=0.01) for x in seen), seen


def red_memory(settings) -> ModelBalls:
    """The ball model, whose red balls near the body are the red-ball memory."""
    return model_balls(settings)


def test_red_memory_keeps_a_ball_that_left_the_view_where_the_pose_puts_it(settings, b, board):
    """Kept in the world frame: as the corrected pose moves and turns, the ball stays put
    in the arena (a memory moved by the commands alone once drifted 0.2 m off a red ball
    in the blind zone while the pose, corrected by landmarks, stayed right)."""
    memory = red_memory(settings)
    board.set(K.POSE, (1.0, 0.0, 0.0))
    board.see(red=[(0.72, 0.1)], frame=1)  # last seen just before the blind zone
    board.tick(memory)
    board.see(frame=2)  # it is now too near to be seen
    board.set(K.POSE, (1.3, 0.05, math.radians(30.0)))
    board.tick(memory)
    (x, y), = board.get(K.RED_MEMORY)
    ex, ey = to_frame((1.72, 0.1), (1.3, 0.05), math.radians(30.0))
    assert x == pytest.approx(ex) and y == pytest.approx(ey)


@pytest.mark.parametrize("frames", [2, 5])
def test_red_memory_forgets_a_ball_seen_in_too_few_frames(settings, b, board, frames):
    """Seen in two frames just before the blind zone, then never again: a false blob (one
    such held the robot off the basket for 90 s), forgotten ``doubt_s`` later. Seen in
    ``trust_frames`` frames, it is a ball, and stays."""
    memory = red_memory(settings)
    board.set(K.POSE, (1.0, 0.0, 0.0))
    for frame in range(frames):
        board.see(red=[(0.80, 0.1)], frame=frame)
        board.tick(memory)
    board.set(K.POSE, (1.2, 0.0, 0.0))  # now too near to be seen
    frame, until = frames, board.now + b.memory.doubt_s + 0.1
    while board.now < until:
        board.see(frame=frame)
        board.tick(memory)
        frame += 1
    assert len(board.get(K.RED_MEMORY)) == (frames >= b.memory.trust_frames)


def test_red_memory_drops_a_ball_the_camera_should_see_but_does_not(settings, b, board):
    memory = red_memory(settings)
    board.see(red=[(1.5, 0.0)], frame=1)
    board.tick(memory)
    assert board.get(K.RED_MEMORY) == ((1.5, 0.0),)
    board.see(frame=2)  # in full view, and not there: a false blob, or a ball that rolled away
    board.tick(memory)
    assert board.get(K.RED_MEMORY) == ()


def test_red_memory_keeps_a_doubtful_ball_until_its_doubt_time_then_forgets_it(settings, b, board):
    memory = red_memory(settings)
    board.set(K.POSE, (1.0, 0.0, 0.0))
    for frame in range(2):  # two frames: fewer than trust_frames
        board.see(red=[(0.80, 0.1)], frame=frame)
        board.tick(memory)
    last_seen = board.now - board.dt
    board.set(K.POSE, (1.2, 0.0, 0.0))  # now in the blind zone
    frame, kept = 2, []
    while board.now < last_seen + b.memory.doubt_s + 0.2:
        board.see(frame=frame)
        board.tick(memory)
        kept.append((board.now - board.dt - last_seen, len(board.get(K.RED_MEMORY))))
        frame += 1
    assert all(n == 1 for age, n in kept if age < b.memory.doubt_s - 1e-6)
    assert all(n == 0 for age, n in kept if age > b.memory.doubt_s + 1e-6)
