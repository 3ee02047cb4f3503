"""Every docs example that claims to compose passes `gddl check` (issue 17).

The marker: a fenced block whose info string is ``gddl composes`` (the fence reads
```` ```gddl composes ````) claims that the block, put next to a copy of the
repository's ``examples/hands/`` and ``examples/mug/`` folders (the hands, the taxonomy
and the mug it may build on), forms a workspace that `gddl check` accepts with no
error. Blocks fenced ```` ```gddl ```` are fragments and make no such claim. Each marked
block is checked through the CLI, as a user would run it.
"""
from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest

from gddl_cli.main import main

from .conftest import EXAMPLES, ROOT

DOCS = sorted((ROOT / "docs").glob("*.md"))
BASES = ("hands", "mug")            # the example folders a composing block may build on
_BLOCK = re.compile(r"^```gddl composes[ \t]*\n(.*?)^```", re.S | re.M)


def _composing_blocks() -> list[tuple[str, str]]:
    out = []
    for doc in DOCS:
        text = doc.read_text(encoding="utf-8")
        for match in _BLOCK.finditer(text):
            line = text.count("\n", 0, match.start()) + 1
            out.append((f"{doc.name}:{line}", match.group(1)))
    return out


def test_the_language_reference_has_a_composing_example():
    assert any(where.startswith("language.md:") for where, _ in _composing_blocks())


@pytest.mark.parametrize("where,block", [pytest.param(w, b, id=w) for w, b in _composing_blocks()])
def test_docs_example_composes(tmp_path, capsys, where, block):
    for name in BASES:
        shutil.copytree(EXAMPLES / name, tmp_path / name)
    (tmp_path / "docs_example.gddl").write_text(block, encoding="utf-8")
    code = main(["check", str(tmp_path)])
    out = capsys.readouterr()
    assert code == 0, f"{where} does not compose:\n{out.out}{out.err}"
    assert "0 error(s)" in out.out + out.err


def test_a_block_that_cannot_compose_fails_the_check(tmp_path, capsys):
    """The check above can fail: the reference's composing example with its tool-use
    task working in the mug's rim frame instead of the grasp frame is the
    `main-frame-mismatch` that issue 17 found in the old `cut_task` example."""
    where, block = next(b for b in _composing_blocks() if b[0].startswith("language.md:"))
    broken = block.replace("task_frame: {grasp}", "task_frame: {mug_top}")
    assert broken != block
    for name in BASES:
        shutil.copytree(EXAMPLES / name, tmp_path / name)
    (tmp_path / "docs_example.gddl").write_text(broken, encoding="utf-8")
    assert main(["check", str(tmp_path)]) == 1
    assert "main-frame-mismatch" in capsys.readouterr().out
