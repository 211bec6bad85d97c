"""``corral myrio-stub``: a loopback listener printing every frame, for benches with no myRIO."""

from __future__ import annotations

import select
import socket
from typing import TextIO

from corral.transport.codec import FrameMap, decode, recv_frame


def format_frame(n: int, data: bytes, fmap: FrameMap) -> str:
    """One printed line for frame ``n``: the mapped commands and the raw values."""
    cmd = decode(data, fmap)
    return (f"frame {n}: forward={cmd.forward:+.3f} left={cmd.left:+.3f} turn={cmd.turn:+.3f} "
            f"roller={cmd.roller:+.3f} lift={cmd.lift:+.3f}")


WATCHDOG_S = 0.25  # a myRIO stops its wheels when no frame came for this long (docs/myrio.md)


def serve(host: str, port: int, fmap: FrameMap, out: TextIO, count: int | None = None,
          watchdog_s: float = WATCHDOG_S) -> int:
    """Accepts one client at a time and prints each decoded frame; returns frames printed.

    Accept one client at a time and print each decoded frame, and a warning when frames
    stop for longer than a myRIO's watchdog; returns frames printed.
    """
    printed = 0
    with socket.create_server((host, port)) as server:
        bound = server.getsockname()
        print(f"myrio-stub listening on {bound[0]}:{bound[1]}", file=out, flush=True)
        while count is None or printed < count:
            conn, peer = server.accept()
            print(f"client {peer[0]}:{peer[1]} connected", file=out, flush=True)
            with conn:
                silent = False
                while count is None or printed < count:
                    if not select.select([conn], [], [], watchdog_s)[0]:
                        if not silent:
                            print(f"warning: no frame for {watchdog_s:g} s: a myRIO's watchdog "
                                  "stops the wheels now", file=out, flush=True)
                        silent = True
                        continue
                    silent = False
                    data = recv_frame(conn)
                    if data is None:
                        print("client disconnected", file=out, flush=True)
                        break
                    printed += 1
                    print(format_frame(printed, data, fmap), file=out, flush=True)
    return printed
