"""The myRIO link inside one process, for benches: the same 96-byte frames, no socket.

A bench runs thousands of missions in lock-step with the simulated world; over loopback TCP
each tick waits on a socket and hands a frame between two threads. This link encodes every
command with the same codec into the same one-slot mailbox as :class:`MyRioClient` (a newer
frame replaces an unsent one), and the simulated myRIO takes the frame from it directly, so a
mission gives the same commands to the bit as over TCP. ``corral sim``, ``corral run`` and
the transport tests keep the real socket.
"""

from __future__ import annotations

from corral.transport.codec import STOP, FrameMap, MotionCommand, encode


class LocalLink:
    """The controller's end of an in-process myRIO link: ``send``, ``healthy``, ``close``.

    It has the client's interface, so the runner cannot tell the two apart; :meth:`take` is
    the myRIO's end.
    """

    def __init__(self, fmap: FrameMap) -> None:
        self._fmap = fmap
        self._pending: bytes | None = None
        self._open = False
        self.connects = 0
        self.frames_sent = 0

    def start(self) -> LocalLink:
        """Connects: like the TCP client, the first frame of the connection is STOP."""
        self._open = True
        self.connects += 1
        self._pending = encode(STOP, self._fmap)
        return self

    @property
    def healthy(self) -> bool:
        """True while connected (nothing between the two ends can fail)."""
        return self._open

    def wait_connected(self, timeout_s: float) -> bool:
        """Connected at once once started; ``timeout_s`` is the client's signature."""
        del timeout_s
        return self._open

    def send(self, cmd: MotionCommand) -> None:
        """Puts ``cmd`` in the mailbox as the newest frame, replacing one not yet taken."""
        if self._open:
            self._pending = encode(cmd, self._fmap)

    def take(self) -> bytes | None:
        """The myRIO's end: the newest frame, or None when none came since the last take."""
        data, self._pending = self._pending, None
        if data is not None:
            self.frames_sent += 1
        return data

    def close(self) -> None:
        """Disconnects; nothing more is delivered."""
        self._open = False
        self._pending = None
