"""End-to-end fixtures: the real `gddl-lsp` process driven by pytest-lsp's client over
stdio, on a copy of the example workspace (so tests may change files on disk)."""
from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest
import pytest_lsp
from lsprotocol import types as lsp
from pytest_lsp import ClientServerConfig, LanguageClient

from tests.conftest import EXAMPLES

SERVER = [sys.executable, "-m", "server.main", "--stdio"]


def copy_examples(dest: Path) -> Path:
    for name in ("spray_bottle", "hands"):
        shutil.copytree(EXAMPLES / name, dest / name)
    return dest


@pytest.fixture(scope="module")
def workspace_dir(tmp_path_factory) -> Path:
    return copy_examples(tmp_path_factory.mktemp("ws")).resolve()


def capabilities(encodings=("utf-16",)) -> lsp.ClientCapabilities:
    return lsp.ClientCapabilities(
        general=lsp.GeneralClientCapabilities(position_encodings=list(encodings)),
        workspace=lsp.WorkspaceClientCapabilities(
            did_change_watched_files=lsp.DidChangeWatchedFilesClientCapabilities(dynamic_registration=True),
            configuration=True, code_lens=lsp.CodeLensWorkspaceClientCapabilities(refresh_support=True)),
        window=lsp.WindowClientCapabilities(work_done_progress=True,
                                           show_document=lsp.ShowDocumentClientCapabilities(support=True)),
        text_document=lsp.TextDocumentClientCapabilities(
            hover=lsp.HoverClientCapabilities(content_format=[lsp.MarkupKind.Markdown]),
            document_symbol=lsp.DocumentSymbolClientCapabilities(hierarchical_document_symbol_support=True),
            completion=lsp.CompletionClientCapabilities(
                completion_item=lsp.ClientCompletionItemOptions(
                    snippet_support=True, documentation_format=[lsp.MarkupKind.Markdown])),
            publish_diagnostics=lsp.PublishDiagnosticsClientCapabilities(version_support=True)))


async def start(client: LanguageClient, root: Path, encodings=("utf-16",), debounce_ms=50):
    if lsp.CLIENT_REGISTER_CAPABILITY not in client.protocol.fm.features:
        client.feature(lsp.CLIENT_REGISTER_CAPABILITY)(lambda params: None)   # as editors accept it
        client.lens_refreshes = 0

        def lens_refresh(params):
            client.lens_refreshes += 1
        client.feature(lsp.WORKSPACE_CODE_LENS_REFRESH)(lens_refresh)
    return await client.initialize_session(lsp.InitializeParams(
        capabilities=capabilities(encodings), root_uri=root.as_uri(),
        workspace_folders=[lsp.WorkspaceFolder(uri=root.as_uri(), name="examples")],
        initialization_options={"diagnostics": {"debounceMs": debounce_ms}}))


@pytest_lsp.fixture(scope="module", config=ClientServerConfig(server_command=SERVER))
async def client(lsp_client: LanguageClient, workspace_dir):
    await start(lsp_client, workspace_dir)
    yield
    await lsp_client.shutdown_session()


async def wait_for_diagnostics(client: LanguageClient, uri: str, predicate=lambda ds: True, limit=60.0):
    """Wait (on notifications, not sleeps) until `uri` has diagnostics satisfying `predicate`."""
    import asyncio

    async def loop():
        while not (uri in client.diagnostics and predicate(client.diagnostics[uri])):
            await client.wait_for_notification(lsp.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
        return client.diagnostics[uri]
    try:
        return await asyncio.wait_for(loop(), limit)
    except asyncio.TimeoutError:
        raise AssertionError(f"no matching diagnostics for {uri}; have {client.diagnostics.get(uri)!r} "
                             f"for {len(client.diagnostics)} files; log: {client.log_messages[-3:]}") from None


def open_doc(client: LanguageClient, path: Path, text: str | None = None, version: int = 1) -> str:
    uri = path.as_uri()
    client.text_document_did_open(lsp.DidOpenTextDocumentParams(text_document=lsp.TextDocumentItem(
        uri=uri, language_id="gddl", version=version, text=text if text is not None else path.read_text())))
    return uri


def replace_all(client: LanguageClient, uri: str, text: str, version: int) -> None:
    client.text_document_did_change(lsp.DidChangeTextDocumentParams(
        text_document=lsp.VersionedTextDocumentIdentifier(uri=uri, version=version),
        content_changes=[lsp.TextDocumentContentChangeWholeDocument(text=text)]))


def position_of(text: str, marker: str, delta: int = 0, occurrence: int = 0) -> lsp.Position:
    """The UTF-16 position of `marker` (+delta code points) in `text`."""
    at = -1
    for _ in range(occurrence + 1):
        at = text.index(marker, at + 1)
    at += delta
    line = text.count("\n", 0, at)
    col = at - (text.rfind("\n", 0, at) + 1)
    prefix = text[at - col:at]
    return lsp.Position(line=line, character=len(prefix.encode("utf-16-le")) // 2)
