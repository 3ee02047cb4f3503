"""Expected diagnostics written beside the offending text in case files.

`//! code` on a line says a diagnostic with that code starts on that line; several codes
may follow, each optionally with a quoted fragment its message must contain:
`//! unknown-unit "did you mean 'cm'"`.
"""
from __future__ import annotations

import re
from pathlib import Path

_MARK = re.compile(r"//!(.*)$")
_ITEM = re.compile(r'([a-z][a-z0-9-]*)(?:\s+"([^"]*)")?')


def expected(path: Path) -> list[tuple[str, int, str, str | None]]:
    """(path, 1-based line, code, message fragment) for every mark in the file."""
    out = []
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        mt = _MARK.search(line)
        if mt:
            for code, fragment in _ITEM.findall(mt.group(1)):
                out.append((str(path.resolve()), number, code, fragment or None))
    return out
