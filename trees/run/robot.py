"""The robot-side tick loop (``corral run``): a fixed rate that no camera or link can stall.

Every tick, on the wall clock:
- take the newest frame from the camera's own thread, if one came, and detect balls in it;
  the Observation is stamped at the frame's capture (its arrival less the latency the
  camera's host-clock timestamp shows, if it is one) and keeps its arrival apart, so the
  safety guard sees its age and ConfirmBalls moves a late frame's balls by the motion since;
- tick the mission (trees.runner), which sends a command or STOP;
- sleep until the next tick.

A stalled camera means no fresh Observation, so the guard's Stop holds the robot; frames
coming back let the mission resume where it stopped. A lost link reads as unhealthy, with
the same effect; the client reconnects by itself and sends STOP first. A camera that fails,
a recording that ends, a mission that ends, Ctrl-C or any error: STOP is sent first.
"""

from __future__ import annotations

import dataclasses
import logging
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TextIO

import py_trees

from corral.perception.detector import BadFrame, Detector
from corral.perception.feed import FrameFeed
from corral.perception.observation import Observation
from corral.perception.realsense import CameraError
from corral.transport.client import MyRioClient
from corral.transport.codec import STOP, MotionCommand
from corral.trees.logs.runlog import ArenaBall, RunLog, tick_view
from corral.trees.mission import command_filters, create_mission_tree
from corral.trees.runner import CommandFilter, Runner
from corral.trees.settings import Settings

log = logging.getLogger(__name__)


MAX_LATENCY_S = 0.5  # a camera timestamp further from the host clock is not on it


def capture_latency(stamp: float, wall_now: float) -> float:
    """How long ago a frame was captured, when its timestamp is on the host clock; else 0.

    How long ago a frame was captured, from its SDK timestamp (s) when that is on the
    host clock (a live D435's global time); 0 for a recording's own timeline.
    """
    late = wall_now - stamp
    return late if 0.0 <= late <= MAX_LATENCY_S else 0.0


@dataclass
class Outcome:
    """How a run on the robot ended."""

    status: str  # SUCCESS, FAILURE, or RUNNING when the camera's recording ended first
    reason: str
    ticks: int
    frames: int
    bad_frames: int
    stop_ticks: int  # ticks that sent STOP


class RobotLoop:
    """The tick loop on the robot: the camera's feed, the runner and the myRIO link."""
    def __init__(self, settings: Settings, feed: FrameFeed, client: MyRioClient,
                 clock: Callable[[], float] = time.monotonic,
                 sleep: Callable[[float], None] = time.sleep,
                 log_file: TextIO | None = None, runlog: RunLog | None = None,
                 root: py_trees.behaviour.Behaviour | None = None,
                 filters: Sequence[CommandFilter] | None = None,
                 until: Callable[[Runner], str | None] | None = None) -> None:
        """The mission's tree and filters unless ``root`` and ``filters`` say otherwise.

        ``until``, asked after every tick, ends the run with its reason when it gives one.
        """
        self.feed, self.clock, self.sleep = feed, clock, sleep
        self.runlog = runlog  # run.mcap and the live view, when asked for
        a = settings.behaviours.arena  # what the robot knows of the arena: where the greens stand
        self.known = [ArenaBall("green", a.green_x_m, side * a.green_half_spacing_m)
                      for side in (1.0, -1.0)]
        self.period = 1.0 / settings.run.tick_hz
        self.detector = Detector(settings.detector, settings.camera)
        self.observation: Observation | None = None
        self.frames = self.bad_frames = self.stop_ticks = 0
        self._stop_requested = threading.Event()

        def send(cmd: MotionCommand) -> None:
            client.send(cmd)
            self.stop_ticks += cmd == STOP
        self.until = until
        self.runner = Runner(create_mission_tree(settings) if root is None else root,
                             clock=clock, perceive=self.perceive, send=send,
                             link_healthy=lambda: client.healthy, log=log_file,
                             filters=command_filters(settings) if filters is None else filters,
                             records=log_file is not None or runlog is not None)

    def perceive(self) -> Observation | None:
        """The newest Observation; a new one only when a new frame came."""
        got = self.feed.poll()
        if got is not None:
            frame, arrived = got
            if self.runlog is not None:
                self.runlog.frame(arrived, frame)
            try:
                obs = self.detector.detect(frame)
            except BadFrame as exc:
                self.bad_frames += 1
                log.warning("camera frame %d dropped: %s", frame.number, exc)
            else:
                self.frames += 1
                self.observation = dataclasses.replace(
                    obs, stamp=arrived - capture_latency(frame.stamp, time.time()),
                    received=arrived)
        return self.observation

    def request_stop(self) -> None:
        """Ask the loop, from another thread, to stop the robot and return."""
        self._stop_requested.set()

    def run(self, max_ticks: int | None = None) -> Outcome:
        """Tick until the mission ends, the camera ends or fails, or ``max_ticks``."""
        status = "RUNNING"
        reason = ""
        next_tick = self.clock()
        try:
            while max_ticks is None or self.runner.ticks < max_ticks:
                if self.feed.error is not None:
                    self.runner.stop()
                    err = self.feed.error
                    if isinstance(err, CameraError):
                        raise CameraError(f"{err}; the robot was stopped") from None
                    raise err
                if self.feed.ended:
                    self.runner.stop()
                    reason = "the camera's recording ended"
                    break
                if self._stop_requested.is_set():
                    self.runner.stop()
                    reason = "stopped on request"
                    break
                status = self.runner.tick().name
                if self.runlog is not None:
                    self.runlog.tick(tick_view(self.runner, self.known))
                if status != "RUNNING":
                    self.runner.stop()
                    reason = f"mission {status.lower()}"
                    break
                why = None if self.until is None else self.until(self.runner)
                if why is not None:
                    self.runner.stop()
                    reason = why
                    break
                next_tick += self.period
                delay = next_tick - self.clock()
                if delay > 0:
                    self.sleep(delay)
                else:  # late: start afresh rather than burst to catch up
                    next_tick = self.clock()
            else:
                self.runner.stop()
                reason = f"stopped after {max_ticks} ticks"
        except BaseException:
            self.runner.stop()
            raise
        return Outcome(status, reason, self.runner.ticks, self.frames, self.bad_frames,
                       self.stop_ticks)
