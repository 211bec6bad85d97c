"""``corral myrio-stub``: a stand-in myRIO on a bench that prints every frame (transport.stub)."""

from __future__ import annotations

import argparse
import sys

from corral.trees.cli.options import add_config, port_number, settings_from


def add_parser(sub: argparse._SubParsersAction) -> None:
    """``corral myrio-stub``'s options."""
    p = sub.add_parser("myrio-stub", help="listen like a myRIO and print every frame received",
                       description="A stand-in for the myRIO on a bench: accepts the TCP "
                                   "client and prints each decoded 96-byte frame.")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default: loopback)")
    p.add_argument("--port", default="4000", help="TCP port (default 4000; 0 = any)")
    p.add_argument("--count", type=int, default=None, help="exit after this many frames")
    add_config(p)
    p.set_defaults(func=handle)


def handle(args: argparse.Namespace) -> int:
    """Listens like a myRIO and prints each frame, until --count frames or Ctrl-C."""
    from corral.transport.stub import serve

    fmap = settings_from(args).myrio.frame
    serve(args.host, port_number("--port", args.port, any_port=True), fmap, sys.stdout,
          count=args.count)
    return 0
