"""Source positions: spans over a file, and the line index that converts offsets.

Offsets and columns count code points (as textX does); editors that count UTF-16 or
UTF-8 convert in the server's position module.
"""
from __future__ import annotations

import bisect
from dataclasses import dataclass


@dataclass(frozen=True)
class Span:
    """A half-open range [start, end) of code-point offsets in `path`; lines and
    columns are 0-based."""

    path: str
    start: int
    end: int
    line: int
    col: int
    end_line: int
    end_col: int

    def contains(self, line: int, col: int) -> bool:
        return (self.line, self.col) <= (line, col) <= (self.end_line, self.end_col)


class LineIndex:
    """Maps offsets of one text to (line, column) and back."""

    def __init__(self, text: str) -> None:
        starts = [0]
        find = text.find
        i = find("\n")
        while i >= 0:
            starts.append(i + 1)
            i = find("\n", i + 1)
        self.starts = starts
        self.length = len(text)

    def position(self, offset: int) -> tuple[int, int]:
        offset = max(0, min(offset, self.length))
        line = bisect.bisect_right(self.starts, offset) - 1
        return line, offset - self.starts[line]

    def offset(self, line: int, col: int) -> int:
        if line >= len(self.starts):
            return self.length
        return min(self.starts[line] + max(col, 0), self.length)

    def span(self, path: str, start: int, end: int) -> Span:
        line, col = self.position(start)
        end_line, end_col = self.position(end)
        return Span(path, start, end, line, col, end_line, end_col)
