"""Document text with the LSP's line ends ("\\r\\n", "\\n", "\\r"; nothing else) and NUL
bytes: unit tests of `server/text.py` and the real server on such documents."""
from __future__ import annotations

from lsprotocol import types as lsp

from server.text import analysed_text, apply_changes, offset_at

from .rawclient import RawClient


def change(l1, c1, l2, c2, text):
    return lsp.TextDocumentContentChangePartial(
        range=lsp.Range(start=lsp.Position(line=l1, character=c1), end=lsp.Position(line=l2, character=c2)), text=text)


def test_every_lsp_line_end_and_no_other():
    text = "a\r\nb\rc\nd\u2028e\x0cf"
    assert [offset_at(text, lsp.Position(line=n, character=0), "utf-16") for n in range(5)] == [0, 3, 5, 7, 12]   # line 4: past the end
    assert apply_changes(text, [change(3, 2, 3, 3, "E")], "utf-16") == "a\r\nb\rc\nd\u2028E\x0cf"


def test_changes_in_utf16_units_and_whole_document():
    text = "x😀y\n"
    assert apply_changes(text, [change(0, 3, 0, 4, "Y")], "utf-16") == "x😀Y\n"
    assert apply_changes(text, [change(0, 5, 0, 9, "Z")], "utf-8") == "x😀Z\n"
    whole = lsp.TextDocumentContentChangeWholeDocument(text="new")
    assert apply_changes(text, [whole, change(0, 3, 0, 3, "!")], "utf-16") == "new!"
    assert apply_changes(text, [change(7, 0, 9, 0, "end")], "utf-16") == text + "end"   # past the end


def test_the_analysis_sees_lone_cr_as_lf_with_the_same_offsets():
    assert analysed_text("a\rb\r\nc\r") == "a\nb\r\nc\n"
    assert analysed_text("plain\n") == "plain\n"


def open_doc(client: RawClient, uri: str, text: str) -> None:
    client.notify("textDocument/didOpen", {"textDocument": {"uri": uri, "languageId": "gddl", "version": 1,
                                                            "text": text}})


def test_cr_only_documents_and_edits_after_other_breaks(tmp_path):
    client = RawClient()
    try:
        client.initialize(tmp_path)
        uri = (tmp_path / "cr.gddl").as_uri()
        open_doc(client, uri, 'a: Affordance {\r  description: "x"\r}\rb: Affordance {}\r')
        symbols = client.call("textDocument/documentSymbol", {"textDocument": {"uri": uri}})["result"]
        assert [(s["name"], s["range"]["start"]["line"], s["range"]["end"]["line"]) for s in symbols] == \
            [("a", 0, 2), ("b", 3, 3)]
        # "\u2028" and "\f" in a comment are no line ends for the client: an edit on the
        # line after them lands where the client means it
        uri2 = (tmp_path / "ls.gddl").as_uri()
        open_doc(client, uri2, "// one\u2028two\x0cthree\nold: Affordance {}\n")
        client.notify("textDocument/didChange", {
            "textDocument": {"uri": uri2, "version": 2},
            "contentChanges": [{"range": {"start": {"line": 1, "character": 0}, "end": {"line": 1, "character": 3}},
                                "text": "renamed"}]})
        names = [s["name"] for s in client.call("textDocument/documentSymbol", {"textDocument": {"uri": uri2}})["result"]]
        assert names == ["renamed"]
    finally:
        client.close()
    assert b"Traceback" not in client.stderr


def test_nul_bytes_are_text_like_any_other(tmp_path):
    client = RawClient()
    try:
        client.initialize(tmp_path)
        uri = (tmp_path / "nul.gddl").as_uri()
        text = 'a: Aff\0ordance {\n  description: "a\0b"\n}\n\0\0b: Affordance {}\n'
        open_doc(client, uri, text)
        for line, width in enumerate(len(s) for s in text.split("\n")):
            for ch in range(width + 1):
                for method in ("textDocument/hover", "textDocument/completion", "textDocument/definition"):
                    reply = client.call(method, {"textDocument": {"uri": uri}, "position": {"line": line, "character": ch}})
                    assert "result" in reply, reply
    finally:
        client.close()
    assert b"Traceback" not in client.stderr
