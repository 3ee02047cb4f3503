"""xacro expansion of `.xacro` robot descriptions, with the PyPI `xacro` package (no ROS).

The only module that imports `xacro`. xacro keeps its state in module globals (file and
macro stacks, substitution arguments) and prints to stderr, so an expansion holds a lock,
captures the output and restores what it patched. xacro evaluates Python: what an
expansion may evaluate and read is gddl_lang.xacro_guard's. `$(find pkg)` resolves through the same
package search as `package://` URIs (gddl_lang.packages).
"""
from __future__ import annotations

import contextlib
import io
import re
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

_LOCK = threading.Lock()
_QUOTED = re.compile(r"['\"]([^'\"\s]{2,})['\"]")


@dataclass(frozen=True)
class XacroError:
    """Why an expansion failed: the message, and the xacro file and 1-based line when known."""

    message: str
    path: str
    line: int | None


@dataclass(frozen=True)
class XacroResult:
    """The expanded URDF text (None on failure), every file the expansion read (the xacro
    itself first, then its includes), and the error if it failed."""

    xml: bytes | None
    sources: tuple[str, ...]
    error: XacroError | None = None


def is_xacro(path: str) -> bool:
    return path.endswith(".xacro")


def _line_of(path: str, message: str) -> int | None:
    """Best effort: the first line of `path` that holds a name quoted in `message`."""
    try:
        lines = Path(path).read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError:
        return None
    for name in _QUOTED.findall(message):
        for number, text in enumerate(lines, 1):
            if name in text:
                return number
    return None


def expand(path: str, args: tuple[tuple[str, str], ...], find_package: Callable[[str], str | None],
           may_read: Callable[[str], str | None] = lambda _: None) -> XacroResult:
    """Expand the xacro file at `path` (absolute) with arguments `args` ((name, value)
    pairs, as `xacro file name:=value` takes them). Its expressions are checked and its
    files opened through `may_read` (a path -> None, or why it may not be read):
    gddl_lang.xacro_guard."""
    import xml.parsers.expat

    import xacro
    from xacro import substitution_args

    from .xacro_guard import installed

    def find(pkg: str) -> str:
        folder = find_package(pkg)
        if folder is None:
            raise xacro.XacroException(f"package '{pkg}' not found for $(find {pkg})")
        return folder

    with _LOCK:
        saved_find = substitution_args._eval_find
        substitution_args._eval_find = find
        captured = io.StringIO()
        try:
            with contextlib.redirect_stderr(captured), contextlib.redirect_stdout(captured), \
                    installed(xacro, substitution_args, may_read):
                doc = xacro.process_file(path, mappings=dict(args))
                text = doc.toprettyxml(indent="  ", encoding="utf-8")
            return XacroResult(text, _sources(path, xacro))
        except xml.parsers.expat.ExpatError as err:
            where = _current_file(xacro, path)
            return XacroResult(None, _sources(path, xacro),
                               XacroError(f"not well-formed XML: {err}", where, getattr(err, "lineno", None)))
        except Exception as err:   # xacro raises XacroException, NameError, ... on bad input
            where = _current_file(xacro, path)
            message = _clean(str(err)) or type(err).__name__
            return XacroResult(None, _sources(path, xacro), XacroError(message, where, _line_of(where, message)))
        finally:
            substitution_args._eval_find = saved_find
            xacro.substitution_args_context["arg"] = {}


def _clean(message: str) -> str:
    """xacro's message on one line, without the exception class it prefixes and the
    repetition it makes when it wraps its own exception."""
    message = re.sub(r"<class '[\w.]+'>:\s*", "", " ".join(message.split()))
    half = len(message) // 2
    if len(message) % 2 == 1 and message[:half] == message[half + 1:]:
        return message[:half]
    return message


def _current_file(xacro, default: str) -> str:
    stack = [f for f in (xacro.filestack or []) if f]
    return str(Path(stack[-1]).resolve()) if stack else default


def _sources(path: str, xacro) -> tuple[str, ...]:
    out = [str(Path(path).resolve())]
    for f in getattr(xacro, "all_includes", []):
        resolved = str(Path(f).resolve())
        if resolved not in out:
            out.append(resolved)
    return tuple(out)
