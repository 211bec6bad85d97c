"""The simulated myRIO: a TCP server on loopback that decodes frames with the project's codec.

The world asks it for the next command once per step, so the simulation runs in lock-step
with the controller; a frame that does not come in time leaves the last command in force,
as the real myRIO would.
"""

from __future__ import annotations

import logging
import socket

from transport.codec import STOP, FrameMap, MotionCommand, decode, recv_frame

log = logging.getLogger(__name__)


class MyRioEndpoint:
    """Listens on 127.0.0.1 (ephemeral port) for the controller's myRIO client."""

    def __init__(self, fmap: FrameMap, timeout_s: float) -> None:
        self.fmap = fmap
        self.timeout_s = timeout_s
        self.server = socket.create_server(("127.0.0.1", 0))
        self.server.settimeout(timeout_s)
        self.conn: socket.socket | None = None
        self.last = STOP
        self.frames = 0
        self.missed = 0

    @property
    def port(self) -> int:
        return int(self.server.getsockname()[1])

    def accept(self) -> None:
        """Take the controller's connection and its opening STOP (every connection starts
        with one), so the lock-step that follows pairs each step with the tick's frame."""
        self.conn, _ = self.server.accept()
        self.conn.settimeout(self.timeout_s)
        first = recv_frame(self.conn)
        if first is not None:
            self.last = decode(first, self.fmap)

    def next_command(self) -> MotionCommand:
        """The next frame's command; the last one holds when none comes within the timeout."""
        try:
            if self.conn is None:
                self.conn, _ = self.server.accept()
                self.conn.settimeout(self.timeout_s)
            data = recv_frame(self.conn)
        except (TimeoutError, OSError) as exc:
            self.missed += 1
            log.warning("simulated myRIO: no frame (%s); the last command holds", exc)
            return self.last
        if data is None:
            self.conn.close()
            self.conn = None
            return self.last
        self.frames += 1
        self.last = decode(data, self.fmap)
        return self.last

    def close(self) -> None:
        if self.conn is not None:
            self.conn.close()
        self.server.close()
