"""Diagnostics as the command line shows them: `file:line:col: severity[code]: message`
lines (paths relative to the working folder where possible) and JSON objects (1-based
lines and columns)."""
from __future__ import annotations

import os

from gddl_lang.diagnostics import Diagnostic


def display_path(path: str) -> str:
    """``path`` relative to the working folder, or as it is when it has no relative form
    (another drive on Windows)."""
    try:
        return os.path.relpath(path)
    except ValueError:
        return path


def format_text(d: Diagnostic) -> str:
    """The one line of a diagnostic (its related notes are `related_lines`)."""
    s = d.span
    return f"{display_path(s.path)}:{s.line + 1}:{s.col + 1}: {d.severity}[{d.code}]: {d.message}"


def related_lines(d: Diagnostic) -> list[str]:
    """The indented `note:` lines of a diagnostic's related spans."""
    return [f"    {display_path(r.span.path)}:{r.span.line + 1}:{r.span.col + 1}: note: {r.message}"
            for r in d.related]
