"""The real-robot corpus: pybullet_data and rtb-data's xacro descriptions, fetched from
PyPI into .cache/ (not committed: they are not ours) by scripts/fetch_corpus.py, which
dev.sh runs; a test run without it fetches them here."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent.parent
WORKSPACES = Path(__file__).resolve().parent / "workspaces"


def _fetch():
    spec = importlib.util.spec_from_file_location("fetch_corpus", ROOT / "scripts" / "fetch_corpus.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.fetch(quiet=True)


@pytest.fixture(scope="session")
def corpus() -> Path:
    return _fetch()


@pytest.fixture(scope="session")
def pybullet_data(corpus) -> Path:
    return corpus / "pybullet_data"
