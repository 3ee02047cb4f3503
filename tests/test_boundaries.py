"""The design's boundaries (DESIGN.md), enforced by walking imports."""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module.split(".")[0])
    return out


def _modules(package: str) -> list[Path]:
    return sorted((ROOT / package).rglob("*.py"))


def test_only_parser_imports_textx():
    users = [p.relative_to(ROOT).as_posix() for pkg in ("gddl_lang", "server", "planner")
             for p in _modules(pkg) if "textx" in _imports(p)]
    assert users == ["gddl_lang/parser.py"]


def test_only_collision_imports_fcl():
    users = [p.relative_to(ROOT).as_posix() for pkg in ("gddl_lang", "server", "planner")
             for p in _modules(pkg) if "fcl" in _imports(p)]
    assert users in ([], ["planner/collision.py"])


def test_only_xacro_expand_imports_xacro():
    users = [p.relative_to(ROOT).as_posix() for pkg in ("gddl_lang", "server", "planner")
             for p in _modules(pkg) if "xacro" in _imports(p)]
    assert users == ["gddl_lang/xacro_expand.py"]


def test_only_batch_cluster_imports_dask():
    users = [p.relative_to(ROOT).as_posix() for pkg in ("gddl_lang", "server", "planner", "gddl_cli")
             for p in _modules(pkg) if _imports(p) & {"dask", "distributed"}]
    assert users == ["planner/batch/cluster.py"]


def test_language_core_is_pure():
    for p in _modules("gddl_lang"):
        if p.name == "cli.py":
            continue
        assert not _imports(p) & {"server", "planner", "pygls", "lsprotocol", "fcl"}, p
        assert "print(" not in p.read_text(encoding="utf-8"), f"{p} prints"


def test_planner_depends_on_the_model_only():
    for p in _modules("planner"):
        assert not _imports(p) & {"server", "textx", "pygls", "lsprotocol"}, p
