"""Document and workspace symbols, folding ranges, semantic tokens."""
from __future__ import annotations

import dataclasses

from lsprotocol import types as lsp

from gddl_lang.ide import outline
from gddl_lang.ide.tokens import TOKEN_MODIFIERS, TOKEN_TYPES, semantic_tokens

from ..convert import uri_to_path
from ..positions import column_to_units

SK = lsp.SymbolKind
SYMBOL_KINDS = {
    "package": SK.Namespace, "object": SK.Class, "robot": SK.Module, "link": SK.Struct, "joint": SK.Interface,
    "frame": SK.Variable, "orientation_frame": SK.Variable, "point": SK.Constant, "body": SK.Object,
    "pose": SK.Field, "affordance": SK.Interface, "region": SK.Struct, "material": SK.Property,
    "motion": SK.Event, "wrench": SK.Event, "task": SK.Function, "primitive_task": SK.Method,
    "virtual_finger": SK.Field, "taxonomy": SK.Enum, "category": SK.Enum, "grasp": SK.EnumMember,
    "manipulator": SK.Class, "hand_part": SK.Field, "subconfiguration": SK.Property,
    "sampler": SK.Operator, "prototype": SK.Class, "template": SK.Property, "specification": SK.Class,
    "dimension": SK.TypeParameter, "unit": SK.Constant, "friction": SK.Property,
}
MAX_SYMBOL_DEPTH = 32     # levels of nested DocumentSymbols (JSON encoders have recursion limits)
LEGEND = lsp.SemanticTokensLegend(token_types=list(TOKEN_TYPES), token_modifiers=list(TOKEN_MODIFIERS))


def register(server) -> None:
    def document_symbol(sym: outline.OutlineSymbol, depth: int = 1) -> lsp.DocumentSymbol:
        if depth < MAX_SYMBOL_DEPTH:
            children = [document_symbol(c, depth + 1) for c in sym.children]
        else:   # deeper nesting is flattened here: every symbol listed, the answer serialisable
            children = [document_symbol(c, depth) for c in _descendants(sym)]
        return lsp.DocumentSymbol(name=sym.name or "?", kind=SYMBOL_KINDS.get(sym.kind, SK.Variable),
                                  detail=sym.detail, range=server.range(sym.span),
                                  selection_range=server.range(sym.selection_span),
                                  children=children)

    @server.request(lsp.TEXT_DOCUMENT_DOCUMENT_SYMBOL, default=[])
    def document_symbols(params: lsp.DocumentSymbolParams):
        path = uri_to_path(params.text_document.uri)
        if path not in server.analysis.files:
            return []
        return [document_symbol(s) for s in outline.document_symbols(server.analysis, path)]

    @server.request(lsp.WORKSPACE_SYMBOL, default=[])
    def workspace_symbols(params: lsp.WorkspaceSymbolParams):
        return [lsp.SymbolInformation(name=s.name, kind=SYMBOL_KINDS.get(s.kind, SK.Variable),
                                      location=server.location(s.span), container_name=s.container or None)
                for s in outline.workspace_symbols(server.analysis, params.query)]

    @server.request(lsp.TEXT_DOCUMENT_FOLDING_RANGE, default=[])
    def folding(params: lsp.FoldingRangeParams):
        path = uri_to_path(params.text_document.uri)
        fs = server.analysis.files.get(path)
        if fs is None:
            return []
        kinds = {"comment": lsp.FoldingRangeKind.Comment, "imports": lsp.FoldingRangeKind.Imports}
        return [lsp.FoldingRange(start_line=f.start_line, end_line=f.end_line, kind=kinds.get(f.kind, lsp.FoldingRangeKind.Region))
                for f in outline.folding_ranges(fs)]

    @server.request(lsp.TEXT_DOCUMENT_SEMANTIC_TOKENS_FULL,
                    options=lsp.SemanticTokensRegistrationOptions(legend=LEGEND, full=True, document_selector=[{"language": "gddl"}]),
                    default=lsp.SemanticTokens(data=[]))
    def tokens(params: lsp.SemanticTokensParams):
        path = uri_to_path(params.text_document.uri)
        positions = server.positions(path) if path else None
        if positions is None:
            return lsp.SemanticTokens(data=[])
        data, last_line, last_col = [], 0, 0
        types = {t: i for i, t in enumerate(TOKEN_TYPES)}
        for tok in semantic_tokens(server.analysis, path):
            line_text = positions.line_text(tok.line)
            col = column_to_units(line_text, tok.col, positions.encoding)
            length = column_to_units(line_text, tok.col + tok.length, positions.encoding) - col
            mods = sum(1 << TOKEN_MODIFIERS.index(m) for m in tok.modifiers if m in TOKEN_MODIFIERS)
            delta_col = col - last_col if tok.line == last_line else col
            data += [tok.line - last_line, delta_col, length, types[tok.type], mods]
            last_line, last_col = tok.line, col
        return lsp.SemanticTokens(data=data)


def _descendants(sym) -> list:
    """Every symbol below `sym`, depth first, as leaves (iterative: any depth)."""
    out, stack = [], list(reversed(sym.children))
    while stack:
        s = stack.pop()
        out.append(dataclasses.replace(s, children=()) if s.children else s)
        stack.extend(reversed(s.children))
    return out
