"""Benchmark of the language server: edit latency and request latencies.

Runs the real `gddl-lsp` over stdio twice: on the example workspace (spray bottle and
hands), and on the same plus a generated workspace of about 1 MB. For each it prints
the time from `didChange` of one small file (affordances.gddl) to the
`publishDiagnostics` of that version (debounce 0), and the round-trip latency of
completion and hover. Goals, as ratios measured in this one run:

- edit latency in the 1 MB workspace at most 2x that in the example workspace;
- completion and hover at most a fifth of one file's full analysis (the example
  workspace's analysis time divided by its number of files, measured in-process).

    python benchmarks/bench_lsp.py [--size BYTES] [--edits N]
"""
from __future__ import annotations

import argparse
import asyncio
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from workspace_gen import generate  # noqa: E402

from lsprotocol import types as lsp  # noqa: E402
from pytest_lsp.client import make_test_lsp_client  # noqa: E402

from gddl_lang.analysis import analyze, discover  # noqa: E402

EXAMPLES = ROOT / "examples"


def example_copy(dest: Path) -> Path:
    for name in ("spray_bottle", "hands"):
        shutil.copytree(EXAMPLES / name, dest / name)
    return dest


def position(text: str, marker: str, delta: int = 0) -> lsp.Position:
    at = text.index(marker) + delta
    line = text.count("\n", 0, at)
    return lsp.Position(line=line, character=at - (text.rfind("\n", 0, at) + 1))


async def measure(root: Path, edits: int, requests: int) -> dict[str, float]:
    client = make_test_lsp_client()
    client.feature(lsp.CLIENT_REGISTER_CAPABILITY)(lambda params: None)
    await client.start_io(sys.executable, "-m", "server.main", "--stdio")
    started = time.perf_counter()
    await client.initialize_session(lsp.InitializeParams(
        capabilities=lsp.ClientCapabilities(), root_uri=root.as_uri(),
        initialization_options={"diagnostics": {"debounceMs": 0}}))
    small = root / "spray_bottle" / "affordances.gddl"
    uri = small.as_uri()
    while uri not in client.diagnostics:
        await client.wait_for_notification(lsp.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
    load = time.perf_counter() - started
    text = small.read_text()
    client.text_document_did_open(lsp.DidOpenTextDocumentParams(text_document=lsp.TextDocumentItem(
        uri=uri, language_id="gddl", version=1, text=text)))
    versions: dict[int, float] = {}

    def on_publish(params):
        if params.uri == uri and params.version in versions and versions[params.version] < 0:
            versions[params.version] = time.perf_counter()
    latencies = []
    for i in range(edits):
        version = i + 2
        edited = text.replace('description: "', f'description: "edit {i} ', 1)
        versions[version] = -1.0
        sent = time.perf_counter()
        client.text_document_did_change(lsp.DidChangeTextDocumentParams(
            text_document=lsp.VersionedTextDocumentIdentifier(uri=uri, version=version),
            content_changes=[lsp.TextDocumentContentChangeWholeDocument(text=edited)]))
        while versions[version] < 0:
            params = await client.wait_for_notification(lsp.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
            on_publish(params)
        latencies.append(versions[version] - sent)
    obj = root / "spray_bottle" / "object.gddl"
    obj_text = obj.read_text()
    doc = lsp.TextDocumentIdentifier(uri=obj.as_uri())
    link_pos = position(obj_text, "link: spray_bottle.", len("link: spray_bottle."))
    hover_pos = position(obj_text, "2.2 cm", 1)
    completion, hover = [], []
    for _ in range(requests):
        t = time.perf_counter()
        items = await client.text_document_completion_async(lsp.CompletionParams(text_document=doc, position=link_pos))
        completion.append(time.perf_counter() - t)
        t = time.perf_counter()
        result = await client.text_document_hover_async(lsp.HoverParams(text_document=doc, position=hover_pos))
        hover.append(time.perf_counter() - t)
    assert items and result is not None, "completion and hover must answer"
    await client.shutdown_session()
    files = len(discover([root]))
    return {"files": files, "load": load, "edit": statistics.median(latencies),
            "completion": statistics.median(completion), "hover": statistics.median(hover)}


def one_file_analysis(root: Path) -> float:
    paths = discover([root])
    analyze([root])   # warm: grammar, standard library, URDFs
    best = min(_timed(lambda: analyze([root])) for _ in range(3))
    return best / len(paths)


def _timed(fn) -> float:
    t = time.perf_counter()
    fn()
    return time.perf_counter() - t


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--size", type=int, default=1_000_000)
    parser.add_argument("--edits", type=int, default=15)
    parser.add_argument("--requests", type=int, default=20)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        small = example_copy(Path(tmp) / "example")
        large = example_copy(Path(tmp) / "large")
        generate(large / "generated", args.size, package="bench")
        per_file = one_file_analysis(small)
        rows = [("example", asyncio.run(measure(small, args.edits, args.requests))),
                (f"+{args.size / 1e6:.1f} MB", asyncio.run(measure(large, args.edits, args.requests)))]
    print(f"{'workspace':>10} {'files':>6} {'load s':>7} {'edit ms':>8} {'completion ms':>14} {'hover ms':>9}")
    for label, r in rows:
        print(f"{label:>10} {r['files']:>6} {r['load']:>7.2f} {r['edit'] * 1e3:>8.1f} "
              f"{r['completion'] * 1e3:>14.2f} {r['hover'] * 1e3:>9.2f}")
    big = rows[1][1]
    print(f"one file's full analysis (example workspace / files): {per_file * 1e3:.1f} ms")
    print(f"edit latency, 1 MB vs example: {big['edit'] / rows[0][1]['edit']:.2f}x (goal <= 2)")
    print(f"completion / one file's analysis: {big['completion'] / per_file:.3f} (goal <= 0.2)")
    print(f"hover / one file's analysis: {big['hover'] / per_file:.3f} (goal <= 0.2)")


if __name__ == "__main__":
    main()
