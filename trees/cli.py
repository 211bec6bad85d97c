"""The ``corral`` command line. User mistakes end in one line on stderr and a non-zero exit;
bugs keep their traceback."""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Callable, Sequence

from trees.settings import Settings, SettingsError, load_settings

USER_ERRORS: tuple[type[Exception], ...] = (SettingsError,)


def _settings(args: argparse.Namespace) -> Settings:
    return load_settings(getattr(args, "config", None))


def cmd_myrio_stub(args: argparse.Namespace) -> int:
    from transport.stub import serve

    fmap = _settings(args).myrio.frame
    serve(args.host, args.port, fmap, sys.stdout, count=args.count)
    return 0


def _add_config(p: argparse.ArgumentParser) -> None:
    p.add_argument("--config", metavar="FILE",
                   help="YAML overlaid on config/default.yaml (only the keys it changes)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="corral",
        description="Controller of the corral ball-collecting robot: a py_trees mission tree "
                    "driving an NI myRIO from RealSense RGB-D frames.")
    parser.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("myrio-stub", help="listen like a myRIO and print every frame received",
                       description="A stand-in for the myRIO on a bench: accepts the TCP "
                                   "client and prints each decoded 96-byte frame.")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default: loopback)")
    p.add_argument("--port", type=int, default=4000, help="TCP port (default 4000; 0 = any)")
    p.add_argument("--count", type=int, default=None, help="exit after this many frames")
    _add_config(p)
    p.set_defaults(func=cmd_myrio_stub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.WARNING,
                        format="%(levelname)s %(name)s: %(message)s")
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except USER_ERRORS as exc:
        print(f"corral: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except OSError as exc:
        if exc.filename is None and exc.errno is None:
            raise
        print(f"corral: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
