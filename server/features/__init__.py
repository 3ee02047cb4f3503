"""LSP features, one module each; `register_all` wires them to a server."""
from __future__ import annotations


def register_all(server) -> None:
    from . import documents, navigation, symbols
    for module in (documents, navigation, symbols):
        module.register(server)
