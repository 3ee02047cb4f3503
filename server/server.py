"""The server with every feature registered."""
from __future__ import annotations

from .app import GddlServer
from .features import register_all


def create_server() -> GddlServer:
    server = GddlServer()
    register_all(server)
    return server
