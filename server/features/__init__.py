"""LSP features, one module each; `register_all` wires them to a server."""
from __future__ import annotations


def register_all(server) -> None:
    from . import documents, formatting, navigation, symbols
    for module in (documents, formatting, navigation, symbols):
        module.register(server)
