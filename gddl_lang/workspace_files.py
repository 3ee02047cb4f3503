"""Which files make up a workspace: every `.gddl` file under the root folders, less
what the folder's `.gddlignore` and the client's `exclude` globs leave out.

One place for the server (`gddl-lsp`), its plan job and the command line (`gddl
check`, `gddl plan`, `gddl format`), so that they all see the same workspace.

`.gddlignore` (in a root folder, the folder given to the CLI or opened in the editor):
one glob a line, `#` starts a comment line. Globs match the path relative to that
folder, written with a leading "/" (`/tests/cases/a.gddl`); `*` also matches "/".
As in `.gitignore`, a glob without a "/" but at its end matches at any depth (`build`
is `**/build`), a trailing "/" means a folder and everything in it (`tests/`), and a
glob that matches a folder excludes what is inside it. Negation (`!`) is not supported:
such lines are ignored. Files given by name (not a folder) are always taken. The file
is read like any other (gddl_lang.paths): a regular file inside its folder, at most
IGNORE_BYTES; anything else (a FIFO, a link to /dev/zero or out of the folder) counts as
no `.gddlignore`.
"""
from __future__ import annotations

import fnmatch
import os
from pathlib import Path
from typing import Iterable, Sequence

from .paths import PathPolicy, Refused, read_text

IGNORE_FILE = ".gddlignore"
IGNORE_BYTES = 1 << 20
SUFFIX = ".gddl"


def normalize(pattern: str) -> str | None:
    """A `.gddlignore` line as an exclude glob over "/relative/path" (None: no glob)."""
    p = pattern.strip()
    if not p or p.startswith("#") or p.startswith("!"):
        return None
    if p.endswith("/"):
        p += "**"
    if not p.startswith("/") and not p.startswith("**"):
        p = ("/" if "/" in p.rstrip("/*") else "**/") + p
    return p


def read_ignore(root: str | os.PathLike) -> tuple[str, ...]:
    """The globs of `root/.gddlignore` (none when it is missing or unreadable)."""
    folder = os.path.realpath(root)
    try:
        text = read_text(Path(root) / IGNORE_FILE, IGNORE_BYTES, IGNORE_FILE, PathPolicy((folder,)))
    except Refused:                    # missing, unreadable, not regular, too large, elsewhere
        return ()
    return tuple(g for g in (normalize(line) for line in text.splitlines()) if g is not None)


def matches(rel: str, patterns: Iterable[str]) -> bool:
    """Whether "/relative/path" or one of the folders above it matches a glob."""
    patterns = tuple(patterns)
    if not patterns:
        return False
    parts = rel.strip("/").split("/")
    candidates = ["/" + "/".join(parts[:i]) for i in range(1, len(parts) + 1)]
    return any(fnmatch.fnmatchcase(c, p) for c in candidates for p in patterns)


def relative(path: str, roots: Sequence[str]) -> tuple[str, str] | None:
    """(root, "/relative/path") for the first root folder holding `path` (None: outside)."""
    for root in roots:
        try:
            return root, "/" + Path(path).relative_to(root).as_posix()
        except ValueError:
            continue
    return None


def excluded(path: str, roots: Sequence[str], exclude: Iterable[str] = ()) -> bool:
    """Whether `path` (absolute) is left out of the workspace of `roots` by the root
    folder's `.gddlignore` or by `exclude` (globs of the same form, from a client)."""
    found = relative(path, roots)
    if found is None:
        return False
    root, rel = found
    return matches(rel, (*read_ignore(root), *exclude))


def workspace_files(roots: Sequence[str | os.PathLike], exclude: Iterable[str] = ()) -> list[str]:
    """The `.gddl` files of the workspace, resolved and sorted: every one under each root
    folder that neither its `.gddlignore` nor `exclude` leaves out, and each root that is
    a file. Symbolic links to folders are not followed (nothing outside is read)."""
    exclude = tuple(exclude)
    found: set[str] = set()
    for root in roots:
        base = Path(root)
        if not base.is_dir():
            if base.is_file() or base.suffix == SUFFIX:
                found.add(str(base.resolve()))
            continue
        base = base.resolve()
        patterns = (*read_ignore(base), *exclude)
        for folder, dirs, files in os.walk(base):
            here = Path(folder)
            rel_here = "" if here == base else "/" + here.relative_to(base).as_posix()
            dirs[:] = sorted(d for d in dirs if not matches(f"{rel_here}/{d}", patterns))
            for name in files:
                if name.endswith(SUFFIX) and not matches(f"{rel_here}/{name}", patterns):
                    p = here / name
                    if p.is_file():
                        found.add(str(p.resolve()))
    return sorted(found)
