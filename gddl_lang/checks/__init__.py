"""Constraint checks over the analysed model (thesis chapters 5 and 7.2).

Each check is a plain function `(analysis, extras) -> Iterable[Diagnostic]`; CHECKS lists
them. They run guarded: a crash in one becomes an internal-error diagnostic.
"""
from __future__ import annotations

from typing import Callable, Iterable

from ..diagnostics import Diagnostic

Check = Callable[..., Iterable[Diagnostic]]
CHECKS: list[Check] = []


def run_checks(analysis, extras: dict) -> list[Diagnostic]:
    from ..analysis import guarded
    out: list[Diagnostic] = []
    for check in CHECKS:
        guarded(f"check {check.__name__}", "", out, lambda c=check: c(analysis, extras))
    return out
