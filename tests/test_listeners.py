"""Every socket corral listens on binds the loopback address unless the user names another."""

from __future__ import annotations

import io

from sim.endpoint import MyRioEndpoint
from transport.stub import serve
from trees.cli import build_parser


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
