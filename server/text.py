"""Open documents' texts as the client has them, with the LSP's line ends: "\\r\\n",
"\\n" and "\\r" each end a line (pygls splits with str.splitlines, which also breaks at
"\\f", "\\x1c", "\\u2028" and others, so an incremental edit after one of those landed on
the wrong line).

The analysis gets `analysed_text`: CR-only line ends as "\\n", every offset unchanged,
so its line numbers are the client's."""
from __future__ import annotations

import re

from lsprotocol import types as lsp

from .positions import units_to_column

_EOL = re.compile(r"\r\n|\r|\n")
_LONE_CR = re.compile(r"\r(?!\n)")


def line_bounds(text: str, line: int) -> tuple[int, int] | None:
    """(start, end before the line end) of `line`, or None past the last line."""
    if "\r" not in text:        # the common case, at C speed (a 1 MB file: about 1 ms)
        head = text.split("\n", line)
        if len(head) <= line:
            return None
        start = len(text) - len(head[-1])
        end = text.find("\n", start)
        return start, (end if end >= 0 else len(text))
    start = 0
    for _ in range(line):
        m = _EOL.search(text, start)
        if m is None:
            return None
        start = m.end()
    m = _EOL.search(text, start)
    return start, (m.start() if m else len(text))


def offset_at(text: str, pos: lsp.Position, encoding: str) -> int:
    """Code-point offset of a client position (clamped to its line; past the end: the end)."""
    bounds = line_bounds(text, pos.line)
    if bounds is None:
        return len(text)
    start, end = bounds
    return start + units_to_column(text[start:end], pos.character, encoding)


def apply_changes(text: str, changes, encoding: str) -> str:
    """`text` after didChange's content changes (ranged or whole-document), in order."""
    for change in changes:
        rng = getattr(change, "range", None)
        if rng is None:
            text = change.text
            continue
        a, b = offset_at(text, rng.start, encoding), offset_at(text, rng.end, encoding)
        if b < a:
            a, b = b, a
        text = text[:a] + change.text + text[b:]
    return text


def analysed_text(text: str) -> str:
    """The text for the analysis: lone "\\r" line ends as "\\n" (same offsets)."""
    return _LONE_CR.sub("\n", text) if "\r" in text else text
