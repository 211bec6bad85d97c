"""The simulated myRIO: a TCP server on loopback that decodes frames with the project's codec.

The world asks it for the next command once per step, so the simulation runs in lock-step
with the controller; a frame that does not come in time leaves the last command in force,
until the myRIO's watchdog stops the wheels: no frame for ``watchdog_s`` of simulated time
and the command is STOP, as the real myRIO's code must do (docs/myrio.md).

For benches the frames can come from an in-process mailbox instead (``frames``: the
controller's :class:`corral.transport.local.LocalLink`), the same bytes without the socket.
"""

from __future__ import annotations

import logging
import socket
from collections.abc import Callable

from corral.transport.codec import STOP, FrameMap, MotionCommand, decode, recv_frame

log = logging.getLogger(__name__)


class MyRioEndpoint:
    """Listens on 127.0.0.1 (ephemeral port) for the controller's myRIO client.

    With ``frames`` it listens on nothing and takes each frame from that mailbox instead.
    """

    GONE_WAIT_S = 0.05  # with the controller gone, each step waits this long for it (wall)

    def __init__(self, fmap: FrameMap, timeout_s: float, watchdog_s: float = 0.0,
                 frames: Callable[[], bytes | None] | None = None) -> None:
        self.fmap = fmap
        self.timeout_s = timeout_s
        self.watchdog_s = watchdog_s  # 0: none, the last command holds for ever
        self.last_frame_at: float | None = None
        self.frames_in = frames
        self.server: socket.socket | None = None
        if frames is None:
            self.server = socket.create_server(("127.0.0.1", 0))
            self.server.settimeout(timeout_s)
        self.conn: socket.socket | None = None
        self.last = STOP
        self.frames = 0
        self.missed = 0

    @property
    def port(self) -> int:
        """The loopback port it listens on (none with an in-process mailbox)."""
        if self.server is None:
            raise RuntimeError("an in-process simulated myRIO listens on no port")
        return int(self.server.getsockname()[1])

    def accept(self) -> None:
        """Takes the controller's connection and its opening STOP.

        Take the controller's connection and its opening STOP (every connection starts
        with one), so the lock-step that follows pairs each step with the tick's frame.
        """
        if self.frames_in is not None:
            first = self.frames_in()
        else:
            assert self.server is not None
            self.conn, _ = self.server.accept()
            self.conn.settimeout(self.timeout_s)
            first = recv_frame(self.conn)
        if first is not None:
            self.last = decode(first, self.fmap)

    def next_command(self, now: float | None = None) -> MotionCommand:
        """The next frame's command at simulated time ``now``, as the myRIO would act on it.

        The next frame's command at simulated time ``now``; the last one holds when none
        comes within the timeout, and STOP once none came for the watchdog's time.
        """
        if self.frames_in is not None:
            data = self.frames_in()
            self.missed += data is None
            return self._took(data, now)
        assert self.server is not None
        try:
            if self.conn is None:
                self.server.settimeout(min(self.timeout_s, self.GONE_WAIT_S))
                self.conn, _ = self.server.accept()
                self.conn.settimeout(self.timeout_s)
            data = recv_frame(self.conn)
        except (TimeoutError, OSError) as exc:
            self.missed += 1
            log.warning("simulated myRIO: no frame (%s)", exc)
            return self._held(now)
        if data is None:
            self.conn.close()
            self.conn = None
        return self._took(data, now)

    def _took(self, data: bytes | None, now: float | None) -> MotionCommand:
        """The command of the frame that came, or the held one when none did."""
        if data is None:
            return self._held(now)
        self.frames += 1
        self.last_frame_at = now
        self.last = decode(data, self.fmap)
        return self.last

    def _held(self, now: float | None) -> MotionCommand:
        """The last command, or STOP once the watchdog has run out."""
        if self.watchdog_s > 0 and now is not None and self.last_frame_at is not None \
                and now - self.last_frame_at >= self.watchdog_s - 1e-9:
            return STOP
        return self.last

    def close(self) -> None:
        """Closes the listening socket and the connection."""
        if self.conn is not None:
            self.conn.close()
        if self.server is not None:
            self.server.close()
