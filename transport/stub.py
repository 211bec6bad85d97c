"""``corral myrio-stub``: a loopback listener printing every frame, for benches with no myRIO."""

from __future__ import annotations

import socket
from typing import TextIO

from transport.codec import FrameMap, decode, recv_frame


def format_frame(n: int, data: bytes, fmap: FrameMap) -> str:
    cmd = decode(data, fmap)
    return (f"frame {n}: forward={cmd.forward:+.3f} left={cmd.left:+.3f} turn={cmd.turn:+.3f} "
            f"roller={cmd.roller:+.3f} lift={cmd.lift:+.3f}")


def serve(host: str, port: int, fmap: FrameMap, out: TextIO, count: int | None = None) -> int:
    """Accept one client at a time and print each decoded frame; returns frames printed."""
    printed = 0
    with socket.create_server((host, port)) as server:
        bound = server.getsockname()
        print(f"myrio-stub listening on {bound[0]}:{bound[1]}", file=out, flush=True)
        while count is None or printed < count:
            conn, peer = server.accept()
            print(f"client {peer[0]}:{peer[1]} connected", file=out, flush=True)
            with conn:
                while count is None or printed < count:
                    data = recv_frame(conn)
                    if data is None:
                        print("client disconnected", file=out, flush=True)
                        break
                    printed += 1
                    print(format_frame(printed, data, fmap), file=out, flush=True)
    return printed
