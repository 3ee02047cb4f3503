"""`gddl-lsp` command line: --stdio and --tcp --port N, protocol only on the channel."""
from __future__ import annotations

import json
import socket
import subprocess
import sys
import time

from tests.conftest import ROOT


def frame(message: dict) -> bytes:
    body = json.dumps({"jsonrpc": "2.0", **message}).encode()
    return b"Content-Length: %d\r\n\r\n" % len(body) + body


def read_frame(stream) -> dict:
    length = 0
    while True:
        line = stream.readline()
        assert line, "the server closed the channel"
        if line in (b"\r\n", b"\n"):
            break
        name, _, value = line.partition(b":")
        assert name.lower() in (b"content-length", b"content-type"), f"not an LSP header: {line!r}"
        if name.lower() == b"content-length":
            length = int(value)
    return json.loads(stream.read(length))


INIT = {"id": 1, "method": "initialize", "params": {"processId": None, "rootUri": None, "capabilities": {}}}


def test_help_names_both_transports():
    out = subprocess.run([sys.executable, "-m", "server.main", "--help"], capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0 and "--stdio" in out.stdout and "--tcp" in out.stdout and "--port" in out.stdout


def test_stdio_carries_only_protocol_frames():
    proc = subprocess.Popen([sys.executable, "-m", "server.main", "--stdio", "--log-level", "DEBUG"], cwd=ROOT,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdin.write(frame(INIT))
    proc.stdin.flush()
    reply = read_frame(proc.stdout)
    assert reply["id"] == 1 and "capabilities" in reply["result"]
    assert reply["result"]["capabilities"]["hoverProvider"]
    proc.stdin.write(frame({"id": 2, "method": "shutdown"}) + frame({"method": "exit"}))
    proc.stdin.flush()
    rest, err = proc.communicate(timeout=30)
    # whatever else came on stdout is frames too (the shutdown reply); logs went to stderr
    assert rest.startswith(b"Content-Length") and b"DEBUG" not in rest
    assert b"DEBUG" in err


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_tcp_port():
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "server.main", "--tcp", "--port", str(port)], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 30
        while True:
            try:
                conn = socket.create_connection(("127.0.0.1", port), timeout=5)
                break
            except OSError:
                assert time.monotonic() < deadline, "the server does not listen"
                time.sleep(0.1)
        with conn:
            conn.sendall(frame(INIT))
            reply = read_frame(conn.makefile("rb"))
        assert reply["id"] == 1 and reply["result"]["serverInfo"]["name"] == "gddl-lsp"
    finally:
        proc.kill()
        proc.wait()
