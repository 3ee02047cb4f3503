"""The framing layer on its own: resynchronisation and the size cap, byte by byte."""
from __future__ import annotations

import json

from server.framing import Fault, Framer, Message


def body(i: int) -> bytes:
    return json.dumps({"jsonrpc": "2.0", "id": i, "method": "m"}).encode()


def framed(i: int) -> bytes:
    b = body(i)
    return b"Content-Length: %d\r\n\r\n" % len(b) + b


def ids(events) -> list:
    return [e.data["id"] if isinstance(e, Message) else ("fault", e.code, e.id) for e in events]


def test_messages_split_at_every_byte_are_read_whole():
    stream = framed(1) + framed(2) + framed(3)
    framer, got = Framer(), []
    for k in range(len(stream)):
        framer.feed(stream[k:k + 1])
        got += framer.events()
    assert ids(got) == [1, 2, 3] and not framer.pending()


def test_a_message_over_the_cap_is_refused_and_never_held_whole():
    framer = Framer(max_message=1000)
    big = json.dumps({"jsonrpc": "2.0", "id": 9, "method": "m", "params": "x" * 5000}).encode()
    framer.feed(b"Content-Length: %d\r\n\r\n" % len(big))
    got = []
    for k in range(0, len(big), 100):
        framer.feed(big[k:k + 100])
        got += framer.events()
        assert len(framer.buf) <= 1200
    framer.feed(framed(10))
    got += framer.events()
    assert ids(got)[-1] == 10
    assert any(isinstance(e, Fault) and e.code == -32600 for e in got)


def test_a_stalled_message_with_a_wrong_length_is_read_from_what_came():
    framer = Framer()
    b = body(4)
    framer.feed(b"Content-Length: %d\r\n\r\n" % (len(b) + 10) + b)
    assert framer.events() == [] and framer.pending()
    assert ids(framer.events(stalled=True)) == [4]
    assert framer.recovered == 1


def test_a_truncated_message_gets_an_error_with_its_id_when_stalled():
    framer = Framer()
    b = body(5)[:-3]
    framer.feed(b"Content-Length: %d\r\n\r\n" % len(b) + b)
    assert ids(framer.events(stalled=True)) == [("fault", -32700, 5)]


def test_garbage_alone_is_skipped_silently():
    framer = Framer()
    framer.feed(b"\x00\x01 random \r\n\r\n noise")
    assert framer.events(stalled=True) == [] and not framer.buf


def test_a_slow_message_is_waited_for_across_stalls():
    framer = Framer()
    whole = framed(6)
    framer.feed(whole[:40])
    assert framer.events(stalled=True) == [] and framer.pending()
    framer.feed(whole[40:])
    assert ids(framer.events()) == [6]
