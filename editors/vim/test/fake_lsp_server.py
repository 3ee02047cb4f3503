#!/usr/bin/env python3
"""A minimal LSP server for lsp_test.lua: answers initialize/shutdown, asks the client
for the `gddl` configuration once initialized, and appends every message it receives
to the JSON-lines file named by $GDDL_FAKE_LSP_RECORD."""
import json
import os
import sys

RECORD = os.environ.get("GDDL_FAKE_LSP_RECORD")


def record(entry: dict) -> None:
    if RECORD:
        with open(RECORD, "a", encoding="utf-8") as f:
            f.write(json.dumps(entry) + "\n")


def send(msg: dict) -> None:
    body = json.dumps({"jsonrpc": "2.0", **msg}).encode("utf-8")
    sys.stdout.buffer.write(b"Content-Length: %d\r\n\r\n" % len(body) + body)
    sys.stdout.buffer.flush()


def read() -> dict | None:
    length = None
    while True:
        line = sys.stdin.buffer.readline()
        if not line:
            return None
        line = line.strip()
        if not line:
            break
        name, _, value = line.decode("ascii").partition(":")
        if name.lower() == "content-length":
            length = int(value)
    return json.loads(sys.stdin.buffer.read(length or 0))


def main() -> None:
    record({"started": True, "argv": sys.argv[1:]})
    while (msg := read()) is not None:
        record({"received": msg})
        method = msg.get("method")
        if method == "initialize":
            send({"id": msg["id"], "result": {"capabilities": {"textDocumentSync": 1}}})
        elif method == "initialized":
            send({"id": "cfg-1", "method": "workspace/configuration",
                  "params": {"items": [{"section": "gddl"}]}})
        elif method == "shutdown":
            send({"id": msg["id"], "result": None})
        elif method == "exit":
            return
        elif "id" in msg and method:
            send({"id": msg["id"], "result": None})


if __name__ == "__main__":
    main()
