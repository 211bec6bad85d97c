"""The in-process myRIO link (transport/local.py): the TCP client's frames without a socket."""

from __future__ import annotations

import pytest

from corral.transport.codec import STOP, MotionCommand, decode, encode
from corral.transport.local import LocalLink


def test_a_connection_opens_with_stop_as_the_tcp_client_s_does(settings):
    fmap = settings.myrio.frame
    link = LocalLink(fmap)
    assert not link.healthy and link.take() is None  # nothing before it connects
    link.start()
    assert link.healthy and link.wait_connected(0.0)
    assert link.take() == encode(STOP, fmap) and link.take() is None


def test_the_mailbox_holds_one_frame_and_a_newer_one_replaces_it(settings):
    fmap = settings.myrio.frame
    link = LocalLink(fmap).start()
    link.take()
    link.send(MotionCommand(forward=0.2))
    link.send(MotionCommand(turn=-0.4))  # not yet taken: replaces the first
    data = link.take()
    assert data is not None and len(data) == 96
    assert data == encode(MotionCommand(turn=-0.4), fmap)  # float32, as on the wire
    assert decode(data, fmap).turn == pytest.approx(-0.4)
    assert link.take() is None and link.frames_sent == 2  # the opening STOP and this one


def test_after_close_nothing_is_delivered(settings):
    link = LocalLink(settings.myrio.frame).start()
    link.close()
    link.send(MotionCommand(forward=1.0))
    assert not link.healthy and link.take() is None
