"""Diagnostics: every problem in user input is one of these values, never an exception."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

from .span import Span

ERROR, WARNING, INFO, HINT = "error", "warning", "information", "hint"

# Every stable code with a one-line summary; docs/diagnostics.md documents each with a
# failing and a fixed example, and a test keeps the two in step.
CODES: dict[str, str] = {
    "syntax-error": "the text does not follow the GDDL grammar",
    "missing-field": "a required member of an element is absent",
    "duplicate-field": "a member is given more than once",
    "invalid-value": "a value is outside what the element accepts",
    "unresolved-reference": "a name does not resolve to any visible declaration",
    "reference-kind-mismatch": "a name resolves, but to an element of the wrong kind",
    "duplicate-declaration": "two declarations share a name in one namespace",
    "import-not-found": "an imported package or name does not exist",
    "unknown-unit": "a unit symbol is not a declared unit",
    "dimension-mismatch": "a quantity has the wrong physical dimension for its place",
    "unit-cycle": "scaled units are defined in terms of each other",
    "urdf-not-found": "an imported URDF file does not exist",
    "urdf-invalid": "an imported URDF file is not valid XML or not a valid robot",
    "urdf-mesh-missing": "a URDF mesh file cannot be found",
    "internal-error": "a bug in the checker; reported instead of crashing",
}


@dataclass(frozen=True)
class Related:
    span: Span
    message: str


@dataclass(frozen=True)
class Diagnostic:
    code: str
    message: str
    span: Span
    severity: str = ERROR
    related: tuple[Related, ...] = ()
    # Machine-readable extras for quick fixes (e.g. {"suggestions": ("m",)}).
    data: Mapping[str, object] = field(default_factory=dict, compare=False, hash=False)

    def sort_key(self) -> tuple:
        return (self.span.path, self.span.start, self.code, self.message)
