"""Quick fixes (code actions) for the fixable diagnostics, and inlay hints of SI values."""
from __future__ import annotations

from lsprotocol import types as lsp

from gddl_lang.ide.fixes import fixes
from gddl_lang.ide.hints import inlay_hints

from ..convert import diagnostic as to_lsp, uri_to_path


def _overlaps(a: lsp.Range, b: lsp.Range) -> bool:
    return (a.start.line, a.start.character) <= (b.end.line, b.end.character) and \
        (b.start.line, b.start.character) <= (a.end.line, a.end.character)


def register(server) -> None:
    @server.request(lsp.TEXT_DOCUMENT_CODE_ACTION,
                    options=lsp.CodeActionOptions(code_action_kinds=[lsp.CodeActionKind.QuickFix]), default=[])
    def code_actions(params: lsp.CodeActionParams):
        path = uri_to_path(params.text_document.uri)
        analysis = server.analysis
        if path not in analysis.files:
            return []
        out = []
        for d in analysis.diagnostics_for(path):
            lsp_diag = to_lsp(d, server.range)
            if not _overlaps(lsp_diag.range, params.range):
                continue
            for fix in fixes(analysis, d):
                out.append(lsp.CodeAction(title=fix.title, kind=lsp.CodeActionKind.QuickFix,
                                          diagnostics=[lsp_diag], is_preferred=fix.is_preferred or None,
                                          edit=server.workspace_edit(fix.edits)))
        out.extend(server.extra_code_actions(path, params))
        return out

    @server.request(lsp.TEXT_DOCUMENT_INLAY_HINT, default=[])
    def hints(params: lsp.InlayHintParams):
        path = uri_to_path(params.text_document.uri)
        positions = server.positions(path) if path else None
        if positions is None:
            return []
        start, end = positions.offset(params.range.start), positions.offset(params.range.end)
        return [lsp.InlayHint(position=positions.position(h.offset), label=h.label, padding_left=True)
                for h in inlay_hints(server.analysis, path, start, end)]
