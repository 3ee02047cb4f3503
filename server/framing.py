"""LSP base-protocol framing (`Content-Length: N\\r\\n\\r\\n` + N bytes of JSON), tolerant
of broken senders: it resynchronises on the next header, caps every message's size and
turns what it cannot read into JSON-RPC errors instead of going deaf.

Pure: `Framer.feed(bytes)` then `Framer.events()` gives `Message`s and `Fault`s; the
transport (`server/transport.py`) does the I/O and the waiting.

Recovery rules (a well-formed stream never reaches them):
- bytes before a header (garbage, the tail of a message whose length was too short, a
  body after a missing or invalid `Content-Length`) are skipped; if they are exactly one
  JSON object they are taken as a message (its sender got the length wrong);
- header names are case-insensitive and lines may end in `\\n` alone;
- a body of the declared length that is not JSON is re-read up to the next header (the
  length was off); when no next header comes (`stalled`), from what was received; a
  body shorter than declared is waited for unless what came is already one JSON object;
- a message larger than `max_message` bytes is skipped with an error, never buffered whole.
"""
from __future__ import annotations

import json
import re
from dataclasses import dataclass
from typing import Any, Union

MAX_MESSAGE = 64 * 2**20       # bytes of one message body
MAX_HEADER = 8 * 2**10         # bytes of one header block
PARSE_ERROR, INVALID_REQUEST = -32700, -32600

_HEADER = re.compile(rb"content-(?:length|type)[ \t]*:", re.I)
_LINE = re.compile(rb"([^\r\n]*)(\r?\n)")
_FIELD = re.compile(rb"([A-Za-z][A-Za-z0-9-]*)[ \t]*:[ \t]*(.*?)[ \t]*")
_ID = re.compile(rb'"id"\s*:\s*(-?\d{1,15}|"(?:[^"\\]|\\.){0,200}")')


@dataclass(frozen=True)
class Message:
    """One JSON-RPC message as decoded JSON (a dict, not yet checked against the spec)."""
    data: dict


@dataclass(frozen=True)
class Fault:
    """A message that could not be read: answer `code`/`message` to `id` (None: unknown)."""
    code: int
    message: str
    id: Union[int, str, None] = None


Event = Union[Message, Fault]


class Framer:
    """Splits a byte stream into messages. Holds at most about `max_message` bytes."""

    def __init__(self, max_message: int = MAX_MESSAGE) -> None:
        self.max_message = max_message
        self.buf = bytearray()
        self.recovered = 0          # messages read despite a framing error (for logs/tests)

    def feed(self, data: bytes) -> None:
        self.buf += data

    def pending(self) -> bool:
        """Whether bytes are waiting for more (the transport then reads with a timeout)."""
        return bool(self.buf)

    def events(self, stalled: bool = False) -> list[Event]:
        """Every message complete in the buffer. `stalled`: no more bytes came for a
        while, so an incomplete message is read from what there is (or dropped)."""
        out: list[Event] = []
        while True:
            event, progressed = self._step(stalled)
            if event is not None:
                out.append(event)
            if not progressed:
                return out

    # -- one step: (event or None, whether bytes were consumed) --------------------------
    def _step(self, stalled: bool) -> tuple[Event | None, bool]:
        if not self.buf:
            return None, False
        header = _HEADER.search(self.buf)
        if header is None or header.start() > 0:
            return self._skip(header.start() if header else None, stalled)
        parsed = self._header_block()
        if parsed is None:                       # header block not complete yet
            if len(self.buf) > MAX_HEADER or stalled:
                del self.buf[:_HEADER.match(self.buf).end()]   # not a header after all
                return Fault(PARSE_ERROR, "malformed message header"), True
            return None, False
        length, start = parsed
        if length is None or length == 0 or length > self.max_message:
            # The body's extent is unknown: drop the header; `_skip` reads the body up to
            # the next header (and rejects it if it is too large).
            del self.buf[:start]
            return None, True
        if len(self.buf) - start < length:
            # Stalled short of the declared length: if what came is a whole JSON object,
            # the length was too large; if not, it is a slow message, still waited for.
            if stalled and _is_object(bytes(self.buf[start:])):
                return self._salvage_to_next(start, stalled=True)
            return None, False
        event = _decode(bytes(self.buf[start:start + length]))
        if not (isinstance(event, Fault) and event.code == PARSE_ERROR):
            del self.buf[:start + length]
            return event, True
        return self._salvage_to_next(start, stalled)

    def _skip(self, end: int | None, stalled: bool) -> tuple[Event | None, bool]:
        """Bytes before the next header (`end`; None: no header yet)."""
        if end is None:
            if len(self.buf) > self.max_message:          # never hold more than a message
                del self.buf[:-32]                        # (keep what may start a header)
                return Fault(INVALID_REQUEST, f"message larger than {self.max_message} bytes"), True
            if not stalled:
                return None, False
            end = len(self.buf)
        chunk, self.buf[:end] = bytes(self.buf[:end]), b""
        if not chunk.strip():
            return None, True
        if len(chunk) > self.max_message:
            return Fault(INVALID_REQUEST, f"message larger than {self.max_message} bytes"), True
        event = _decode(chunk)
        if isinstance(event, Message):
            self.recovered += 1
            return event, True
        # Garbage: answer only if it names a request we can point to.
        return (event if event.id is not None else None), True

    def _salvage_to_next(self, start: int, stalled: bool) -> tuple[Event | None, bool]:
        """The declared length was wrong: the body runs to the next header (or, stalled,
        to the end of what was received)."""
        nxt = _HEADER.search(self.buf, start)
        if nxt is None and not stalled:
            return None, False
        end = nxt.start() if nxt is not None else len(self.buf)
        chunk = bytes(self.buf[start:end])
        del self.buf[:end]
        event = _decode(chunk)
        if isinstance(event, Message):
            self.recovered += 1
        return event, True

    def _header_block(self) -> tuple[int | None, int] | None:
        """(Content-Length or None if missing/invalid, offset of the body) of the header
        block at the start of the buffer; None while it is incomplete. A line that is not
        a header ends the block too (a missing blank line)."""
        pos, length, seen = 0, None, False
        while True:
            line = _LINE.match(self.buf, pos)
            if line is None:
                return None
            text = line.group(1)
            if not text.strip():
                return length, line.end()
            field = _FIELD.fullmatch(text)
            if field is None:
                return length, pos
            if field.group(1).lower() == b"content-length" and not seen:
                seen = True
                value = field.group(2)
                if value.isdigit():     # (a huge number is just "too large")
                    length = int(value) if len(value) <= 18 else self.max_message + 1
            pos = line.end()


def _decode(body: bytes) -> Event:
    """A body as a message, or the fault to answer."""
    try:
        data = json.loads(body.decode("utf-8"))
    except UnicodeDecodeError:
        return Fault(PARSE_ERROR, "message body is not UTF-8", _guess_id(body))
    except RecursionError:
        return Fault(PARSE_ERROR, "message nested too deeply", _guess_id(body))
    except ValueError as err:
        return Fault(PARSE_ERROR, f"message body is not JSON: {err}", _guess_id(body))
    if not isinstance(data, dict):
        return Fault(INVALID_REQUEST, "a message must be a JSON object (LSP has no batches)")
    return Message(data)


def _is_object(body: bytes) -> bool:
    try:
        return isinstance(json.loads(body.decode("utf-8")), dict)
    except (ValueError, RecursionError):     # (UnicodeDecodeError is a ValueError)
        return False


def _guess_id(body: bytes) -> Any:
    """The request id in a body that is not JSON, so its sender gets an answer."""
    match = _ID.search(body[:4096])
    if match is None:
        return None
    try:
        return json.loads(match.group(1))
    except ValueError:
        return None
