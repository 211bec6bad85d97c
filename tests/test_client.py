"""The myRIO TCP client against a real loopback listener."""

from __future__ import annotations

import socket

from tests.conftest import link_to
from transport.client import MyRioClient
from transport.codec import FRAME_BYTES, MotionCommand, decode, recv_frame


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
        assert _next_command(conn, settings) == MotionCommand(forward=0.125)
        conn.close()
        listener.close()  # the myRIO reboots

        server2 = socket.create_server(("127.0.0.1", port))
        server2.settimeout(10)
        # the client notices the dead peer by itself, reconnects with backoff
        conn2 = _accept(server2)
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
