"""The one place where LSP positions meet code-point offsets.

The analysis counts code points (as textX does). LSP clients count UTF-16 code units
(the default, VS Code), UTF-8 bytes or code points, as negotiated at initialisation.
Lines are split at "\\n" only (a "\\r" before it is part of the line's text, as the
analysis sees it)."""
from __future__ import annotations

from lsprotocol import types as lsp

from gddl_lang.span import LineIndex, Span

UTF8, UTF16, UTF32 = "utf-8", "utf-16", "utf-32"


def _units(ch: str, encoding: str) -> int:
    cp = ord(ch)
    if encoding == UTF16:
        return 2 if cp > 0xFFFF else 1
    if encoding == UTF8:
        return 1 if cp < 0x80 else 2 if cp < 0x800 else 3 if cp < 0x10000 else 4
    return 1


def column_to_units(line_text: str, col: int, encoding: str) -> int:
    """Code-point column -> column in the client's units."""
    if encoding == UTF32 or line_text.isascii():
        return col
    return sum(_units(ch, encoding) for ch in line_text[:col])


def units_to_column(line_text: str, units: int, encoding: str) -> int:
    """Column in the client's units -> code-point column (clamped to the line; a position
    inside a surrogate pair or a UTF-8 sequence moves to the character's start)."""
    if encoding == UTF32 or line_text.isascii():
        return min(max(units, 0), len(line_text))
    count = 0
    for i, ch in enumerate(line_text):
        step = _units(ch, encoding)
        if count + step > units:
            return i
        count += step
    return len(line_text)


class Positions:
    """Conversions for one text in one encoding."""

    def __init__(self, text: str, encoding: str, index: LineIndex | None = None) -> None:
        self.text = text
        self.encoding = encoding
        self.index = index or LineIndex(text)

    def line_text(self, line: int) -> str:
        starts = self.index.starts
        if line >= len(starts):
            return ""
        end = starts[line + 1] - 1 if line + 1 < len(starts) else len(self.text)
        return self.text[starts[line]:end]

    def offset(self, pos: lsp.Position) -> int:
        """LSP position -> code-point offset (clamped to the text)."""
        if pos.line >= len(self.index.starts):
            return len(self.text)
        col = units_to_column(self.line_text(pos.line), pos.character, self.encoding)
        return self.index.offset(pos.line, col)

    def position(self, offset: int) -> lsp.Position:
        line, col = self.index.position(offset)
        return lsp.Position(line=line, character=column_to_units(self.line_text(line), col, self.encoding))

    def range(self, start: int, end: int) -> lsp.Range:
        return lsp.Range(start=self.position(start), end=self.position(end))


def span_range(span: Span, positions: Positions | None) -> lsp.Range:
    """A span as an LSP range: through the file's text when known, else its line/columns
    (URDF lines, whose columns are 0)."""
    if positions is not None:
        return positions.range(span.start, span.end)
    return lsp.Range(start=lsp.Position(line=span.line, character=span.col),
                     end=lsp.Position(line=span.end_line, character=span.end_col))
