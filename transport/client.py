"""TCP client to the myRIO: a background sender so the tick loop never blocks on the network.

The tick loop calls :meth:`MyRioClient.send`, which only drops the newest frame into a
one-slot mailbox. A sender thread connects (with a timeout), sets TCP_NODELAY, sends STOP
as the first frame of every connection, then the newest frame, and on any error closes and
reconnects with capped exponential backoff.
"""

from __future__ import annotations

import logging
import select
import socket
import threading
from dataclasses import dataclass, field

from corral.transport.codec import STOP, FrameMap, MotionCommand, encode

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class LinkSettings:
    """Address and timing of the myRIO link (config key ``myrio``)."""

    host: str
    port: int = field(metadata={"range": (0, 65535)})
    connect_timeout_s: float = field(metadata={"range": (0.01, 30.0)})
    send_timeout_s: float = field(metadata={"range": (0.01, 30.0)})
    backoff_initial_s: float = field(metadata={"range": (0.001, 10.0)})
    backoff_max_s: float = field(metadata={"range": (0.001, 60.0)})
    frame: FrameMap


class MyRioClient:
    """Sends MotionCommands to the myRIO; ``healthy`` says whether the last send got through."""

    def __init__(self, link: LinkSettings) -> None:
        self._link = link
        self._cond = threading.Condition()
        self._pending: bytes | None = None
        self._stopping = False
        self._sock: socket.socket | None = None
        self._healthy = False
        self._connected = threading.Event()
        self.connects = 0
        self.frames_sent = 0
        self._thread = threading.Thread(target=self._run, name="myrio-sender", daemon=True)

    def start(self) -> MyRioClient:
        """Starts the sender thread; returns self."""
        self._thread.start()
        return self

    @property
    def healthy(self) -> bool:
        """True when the last send got through."""
        return self._healthy

    def wait_connected(self, timeout_s: float) -> bool:
        """Wait (at start-up, not in the tick loop) until the first connection is made."""
        return self._connected.wait(timeout_s)

    def send(self, cmd: MotionCommand) -> None:
        """Queue ``cmd`` as the newest frame; an older unsent frame is replaced, never waited on."""
        data = encode(cmd, self._link.frame)
        with self._cond:
            self._pending = data
            self._cond.notify()

    def close(self) -> None:
        """Send a last STOP if connected, then stop the thread and close the socket."""
        with self._cond:
            self._stopping = True
            self._cond.notify()
        if self._thread.is_alive():
            self._thread.join(timeout=self._link.connect_timeout_s + self._link.send_timeout_s + 1)
        if self._sock is not None:
            try:
                self._sock.settimeout(self._link.send_timeout_s)
                self._sock.sendall(encode(STOP, self._link.frame))
            except OSError:
                pass
            self._sock.close()
            self._sock = None
        self._healthy = False

    def __enter__(self) -> MyRioClient:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _run(self) -> None:
        backoff = self._link.backoff_initial_s
        while True:
            if self._sock is None:
                if self._connect():
                    backoff = self._link.backoff_initial_s
                else:
                    with self._cond:
                        if self._cond.wait_for(lambda: self._stopping, timeout=backoff):
                            return
                    backoff = min(2 * backoff, self._link.backoff_max_s)
                    continue
            with self._cond:
                self._cond.wait_for(lambda: self._stopping or self._pending is not None,
                                    timeout=self._link.backoff_max_s)
                if self._stopping:
                    return
                data, self._pending = self._pending, None
            if data is None:
                self._check_peer()
            else:
                self._send(data)

    def _connect(self) -> bool:
        link = self._link
        try:
            sock = socket.create_connection((link.host, link.port), timeout=link.connect_timeout_s)
        except OSError as exc:
            if self._healthy or self.connects == 0:
                log.warning("myRIO %s:%d not reachable: %s", link.host, link.port, exc)
            self._healthy = False
            return False
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        sock.settimeout(link.send_timeout_s)
        try:  # whatever was pending, a fresh link starts from standstill
            sock.sendall(encode(STOP, link.frame))
        except OSError as exc:
            log.warning("myRIO %s:%d: first STOP not sent: %s", link.host, link.port, exc)
            sock.close()
            return False
        self._sock = sock
        self.connects += 1
        self._healthy = True
        self._connected.set()
        log.info("myRIO connected at %s:%d", link.host, link.port)
        return True

    def _check_peer(self) -> None:
        """A peer that closed shows as readable with no data; anything it sends is ignored."""
        assert self._sock is not None
        readable, _, _ = select.select([self._sock], [], [], 0)
        if readable:
            try:
                if self._sock.recv(4096):
                    return
            except OSError:
                pass
            self._drop("peer closed the connection")

    def _send(self, data: bytes) -> None:
        self._check_peer()
        if self._sock is None:
            return
        try:
            self._sock.sendall(data)
            self.frames_sent += 1
            self._healthy = True
        except OSError as exc:
            self._drop(str(exc))

    def _drop(self, why: str) -> None:
        log.warning("myRIO link lost: %s", why)
        if self._sock is not None:
            self._sock.close()
        self._sock = None
        self._healthy = False
