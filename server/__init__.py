"""`gddl-lsp`: the GDDL language server (pygls). The only package that knows LSP."""
