"""Every socket corral listens on binds the loopback address unless the user names another."""

from __future__ import annotations

import dataclasses
import io
import socket

from corral.sim.endpoint import MyRioEndpoint
from corral.transport.stub import serve
from corral.trees.cli import build_parser
from corral.trees.logs.runlog import RunLog


def test_the_simulated_myrio_listens_on_loopback_only(settings):
    endpoint = MyRioEndpoint(settings.myrio.frame, 1.0)
    try:
        assert endpoint.server.getsockname()[0] == "127.0.0.1"
    finally:
        endpoint.close()


def test_myrio_stub_listens_on_loopback_unless_told_otherwise(settings):
    args = build_parser().parse_args(["myrio-stub"])
    assert args.host == "127.0.0.1"
    out = io.StringIO()
    serve(args.host, 0, settings.myrio.frame, out, count=0)  # bind, report, return
    assert out.getvalue().startswith("myrio-stub listening on 127.0.0.1:")


def _listening_address(port: int) -> str:
    """The local address a TCP socket listens on at ``port``, from /proc/net/tcp{,6}."""
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(table) as rows:
            for row in list(rows)[1:]:
                local, state = row.split()[1], row.split()[3]
                address, hex_port = local.split(":")
                if state == "0A" and int(hex_port, 16) == port:  # 0A: LISTEN
                    if len(address) == 8:
                        return socket.inet_ntop(socket.AF_INET, bytes.fromhex(address)[::-1])
                    return socket.inet_ntop(socket.AF_INET6, b"".join(
                        bytes.fromhex(address[i:i + 8])[::-1] for i in range(0, 32, 8)))
    raise AssertionError(f"nothing listens on port {port}")


def test_the_foxglove_live_view_listens_on_loopback_only(settings, tmp_path):
    log = RunLog(dataclasses.replace(settings.log, live_port=0), settings.camera, (5.0, 3.0),
                 live=True, never_wait=True)
    try:
        assert _listening_address(log.port) == "127.0.0.1"
    finally:
        log.close()
