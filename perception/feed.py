"""FrameFeed: a frame source on its own thread, so the tick loop never waits for a camera.

The thread pulls frames from the source (which may block inside the SDK, with a bounded
wait) and keeps only the newest one, stamped with its arrival on the tick loop's clock. The
tick loop polls: a new frame or nothing, at once. A source that raises or ends is reported,
and the tick loop decides what follows (it stops the robot first).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable, Iterator

from corral.perception.frame import Frame


class FrameFeed:
    """Frames from a source on their own thread; the tick loop takes the newest."""
    def __init__(self, frames: Iterable[Frame], clock: Callable[[], float],
                 name: str = "camera") -> None:
        self._frames = frames
        self._clock = clock
        self._lock = threading.Lock()
        self._newest: tuple[Frame, float] | None = None
        self._stop = threading.Event()
        self._done = threading.Event()
        self.error: BaseException | None = None
        self.received = 0
        self._thread = threading.Thread(target=self._run, name=f"{name}-feed", daemon=True)

    def start(self) -> FrameFeed:
        """Starts the reader thread; returns self."""
        self._thread.start()
        return self

    def _run(self) -> None:
        it: Iterator[Frame] = iter(self._frames)
        try:
            for frame in it:
                arrived = self._clock()
                with self._lock:
                    self._newest = (frame, arrived)
                    self.received += 1
                if self._stop.is_set():
                    break
        except BaseException as exc:  # noqa: BLE001 - handed to the tick loop, raised there
            self.error = exc
        finally:
            close = getattr(it, "close", None)
            if close is not None:
                try:
                    close()
                except Exception as exc:  # noqa: BLE001 - an error at the end still counts
                    self.error = self.error or exc
            self._done.set()

    def poll(self) -> tuple[Frame, float] | None:
        """The newest frame not yet taken and when it arrived, or None; never waits."""
        with self._lock:
            got, self._newest = self._newest, None
        return got

    @property
    def ended(self) -> bool:
        """The source finished (or failed) and every frame it gave has been taken."""
        with self._lock:
            return self._done.is_set() and self._newest is None

    def close(self, timeout_s: float = 2.0) -> None:
        """Ask the thread to stop after the frame it waits for; give it ``timeout_s``."""
        self._stop.set()
        self._thread.join(timeout_s)
