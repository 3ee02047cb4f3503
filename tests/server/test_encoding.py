"""A client that negotiates UTF-8 positions gets byte columns, before and after
non-ASCII text."""
from __future__ import annotations

import pytest
import pytest_lsp
from lsprotocol import types as lsp
from pytest_lsp import ClientServerConfig, LanguageClient

from .conftest import SERVER, open_doc, replace_all, start, wait_for_diagnostics

pytestmark = pytest.mark.asyncio(loop_scope="module")


@pytest_lsp.fixture(scope="module", config=ClientServerConfig(server_command=SERVER))
async def utf8_client(lsp_client: LanguageClient, workspace_dir):
    result = await start(lsp_client, workspace_dir, encodings=("utf-8", "utf-16"))
    lsp_client.negotiated = result.capabilities.position_encoding
    yield
    await lsp_client.shutdown_session()


async def test_utf8_columns(utf8_client, workspace_dir):
    assert utf8_client.negotiated == lsp.PositionEncodingKind.Utf8
    path = workspace_dir / "spray_bottle" / "object.gddl"
    text = path.read_text()
    edited = text.replace("  kinematics: spray_bottle", "  /* ü😀✓ */ kinematics: spray_bottle", 1)
    uri = open_doc(utf8_client, path, text, version=1)
    replace_all(utf8_client, uri, edited, version=2)
    await wait_for_diagnostics(utf8_client, uri)
    line_no = edited[:edited.index("kinematics: spray_bottle")].count("\n")
    line = edited.splitlines()[line_no]
    col_cp = line.index("spray_bottle")
    col_bytes = len(line[:col_cp].encode("utf-8"))
    assert col_bytes == col_cp + 1 + 3 + 2       # ü: 2 bytes, 😀: 4, ✓: 3
    result = await utf8_client.text_document_hover_async(lsp.HoverParams(
        text_document=lsp.TextDocumentIdentifier(uri=uri), position=lsp.Position(line=line_no, character=col_bytes + 1)))
    assert result is not None and "URDF robot" in result.contents.value
    assert result.range.start == lsp.Position(line=line_no, character=col_bytes)
    replace_all(utf8_client, uri, text, version=3)
