"""The myRIO TCP client against a real loopback listener."""

from __future__ import annotations

import socket

from corral.transport.client import MyRioClient
from corral.transport.codec import FRAME_BYTES, STOP, MotionCommand, decode, recv_frame
from tests.conftest import link_to


def _accept(server: socket.socket) -> socket.socket:
    conn, _ = server.accept()
    conn.settimeout(10)
    return conn


def _next_command(conn: socket.socket, settings) -> MotionCommand:
    data = recv_frame(conn)
    assert data is not None
    return decode(data, settings.myrio.frame)


def test_connects_with_nodelay_and_delivers_frames(settings, listener):
    port = listener.getsockname()[1]
    with MyRioClient(link_to(settings, port)) as client:
        client.send(MotionCommand(forward=0.5))
        conn = _accept(listener)
        assert _next_command(conn, settings) == STOP  # every connection starts stopped
        assert _next_command(conn, settings) == MotionCommand(forward=0.5)
        client.send(MotionCommand(turn=-0.25))
        assert _next_command(conn, settings) == MotionCommand(turn=-0.25)
        assert client.healthy
        assert client._sock.getsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY) == 1
    # close() sends a last STOP
    assert _next_command(conn, settings) == MotionCommand()
    conn.close()


def test_reconnects_after_listener_restarts(settings, listener):
    port = listener.getsockname()[1]
    link = link_to(settings, port, backoff_initial_s=0.01, backoff_max_s=0.05)
    with MyRioClient(link) as client:
        client.send(MotionCommand(forward=0.125))
        conn = _accept(listener)
        assert _next_command(conn, settings) == STOP
        assert _next_command(conn, settings) == MotionCommand(forward=0.125)
        conn.close()
        listener.close()  # the myRIO reboots

        server2 = socket.create_server(("127.0.0.1", port))
        server2.settimeout(10)
        # the client notices the dead peer by itself, reconnects with backoff
        client.send(MotionCommand(left=0.375))  # pending while the link is down
        conn2 = _accept(server2)
        assert _next_command(conn2, settings) == STOP  # STOP is the first frame after it
        client.send(MotionCommand(left=0.375))
        while _next_command(conn2, settings) != MotionCommand(left=0.375):
            pass
        assert client.connects == 2 and client.healthy
        conn2.close()
        server2.close()


def test_send_never_blocks_when_peer_is_gone(settings):
    # a port with nothing listening: every connect is refused
    probe = socket.create_server(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()
    with MyRioClient(link_to(settings, port, backoff_initial_s=0.01)) as client:
        for i in range(2000):
            client.send(MotionCommand(forward=i / 2000))
        assert not client.healthy
        assert client.frames_sent == 0


def test_send_never_blocks_when_peer_stops_reading(settings, listener):
    """A peer that accepts but never reads fills the socket buffers; the tick loop's
    send() still returns at once, and frames are coalesced, not queued."""
    port = listener.getsockname()[1]
    n = 20000  # 1.9 MB of frames, far more than the loopback buffers hold
    client = MyRioClient(link_to(settings, port, send_timeout_s=0.5)).start()
    client.send(MotionCommand())
    conn = _accept(listener)
    for i in range(n):
        client.send(MotionCommand(forward=i / n))
    assert client.frames_sent < n
    client.close()
    conn.close()
    assert FRAME_BYTES == 96


def test_a_peer_that_sends_garbage_back_is_ignored(settings, listener):
    """Whatever the peer sends (here: random bytes, continuously) is read and dropped; the
    frames still go out and close() still ends."""
    import random
    import threading

    port = listener.getsockname()[1]
    client = MyRioClient(link_to(settings, port)).start()
    conn = _accept(listener)
    done = threading.Event()

    def babble() -> None:
        rng = random.Random(3)
        while not done.is_set():
            try:
                conn.sendall(bytes(rng.randrange(256) for _ in range(rng.randrange(1, 300))))
            except OSError:
                return
    threading.Thread(target=babble, daemon=True).start()
    assert _next_command(conn, settings) == STOP
    for i in range(1, 200):
        client.send(MotionCommand(forward=i / 256))  # exact in float32
        got = _next_command(conn, settings)
        while got != MotionCommand(forward=i / 256):  # coalesced frames may be skipped
            got = _next_command(conn, settings)
    assert client.healthy
    client.close()
    done.set()
    conn.close()
