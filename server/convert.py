"""Values of gddl_lang (spans, diagnostics) as LSP values."""
from __future__ import annotations

from pathlib import Path

from lsprotocol import types as lsp
from pygls.uris import from_fs_path, to_fs_path

from gddl_lang.diagnostics import ERROR, HINT, INFO, WARNING, Diagnostic

SEVERITY = {ERROR: lsp.DiagnosticSeverity.Error, WARNING: lsp.DiagnosticSeverity.Warning,
            INFO: lsp.DiagnosticSeverity.Information, HINT: lsp.DiagnosticSeverity.Hint}


def uri_to_path(uri: str) -> str | None:
    path = to_fs_path(uri)
    return str(Path(path).resolve()) if path else None


def path_to_uri(path: str) -> str:
    return from_fs_path(path) or path


def diagnostic(d: Diagnostic, ranges) -> lsp.Diagnostic:
    """`ranges(span) -> lsp.Range` converts in the span's own file."""
    related = [lsp.DiagnosticRelatedInformation(
        location=lsp.Location(uri=path_to_uri(r.span.path), range=ranges(r.span)), message=r.message)
        for r in d.related]
    data = {"code": d.code, **{k: list(v) if isinstance(v, tuple) else v for k, v in d.data.items()
                               if isinstance(v, (str, int, float, bool, list, tuple))}}
    return lsp.Diagnostic(range=ranges(d.span), message=d.message, severity=SEVERITY.get(d.severity),
                          code=d.code, source="gddl", related_information=related or None, data=data)
