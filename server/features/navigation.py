"""Hover, go to definition, find references, rename."""
from __future__ import annotations

from lsprotocol import types as lsp

from gddl_lang.ide import hover as hover_query
from gddl_lang.ide import navigation as nav

from ..convert import uri_to_path


def register(server) -> None:
    def where(params) -> tuple[str, int] | None:
        path = uri_to_path(params.text_document.uri)
        positions = server.positions(path) if path else None
        if positions is None:
            return None
        return path, positions.offset(params.position)

    @server.request(lsp.TEXT_DOCUMENT_HOVER)
    def hover(params: lsp.HoverParams):
        at = where(params)
        if at is None:
            return None
        result = hover_query.hover(server.analysis, *at)
        if result is None:
            return None
        kind = lsp.MarkupKind.Markdown if server.supports_markdown("hover") else lsp.MarkupKind.PlainText
        return lsp.Hover(contents=lsp.MarkupContent(kind=kind, value=result.markdown), range=server.range(result.span))

    @server.request(lsp.TEXT_DOCUMENT_DEFINITION)
    def definition(params: lsp.DefinitionParams):
        at = where(params)
        if at is None:
            return None
        return [server.location(span) for span in nav.definition(server.analysis, *at)] or None

    @server.request(lsp.TEXT_DOCUMENT_REFERENCES)
    def references(params: lsp.ReferenceParams):
        at = where(params)
        if at is None:
            return None
        spans = nav.references(server.analysis, *at, include_declaration=params.context.include_declaration)
        return [server.location(span) for span in spans]

    @server.request(lsp.TEXT_DOCUMENT_PREPARE_RENAME, whole=True)
    def prepare_rename(params: lsp.PrepareRenameParams):
        at = where(params)
        if at is None:
            return None
        result = nav.prepare_rename(server.analysis, *at)
        if isinstance(result, nav.RenameRefusal):
            server.show_warning(result.message)
            return None
        return server.range(result)

    @server.request(lsp.TEXT_DOCUMENT_RENAME, options=lsp.RenameOptions(prepare_provider=True), whole=True)
    def rename(params: lsp.RenameParams):
        at = where(params)
        if at is None:
            return None
        result = nav.rename(server.analysis, *at, params.new_name)
        if isinstance(result, nav.RenameRefusal):
            server.show_warning(result.message)
            return None
        return server.workspace_edit(result)
