"""`analyze`: a workspace of .gddl files (and the URDF files they import) to a semantic
model plus diagnostics. Never raises on user input: a crash inside a phase or a check
becomes one `internal-error` diagnostic.
"""
from __future__ import annotations

import dataclasses
import math
import os
import traceback
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType
from typing import Callable, Iterable, Iterator, Mapping, Sequence, TypeVar

from . import model as m
from .binder import Symbol, SymbolIndex
from .diagnostics import ERROR, Diagnostic
from .paths import MAX_SOURCE_BYTES, PathPolicy, Refused, read_text
from .source import FileSyntax, parse_file
from .span import Span
from .workspace_files import workspace_files

STDLIB_PATH = str(Path(__file__).with_name("stdlib") / "units.gddl")
T = TypeVar("T", bound=m.Decl)


@dataclass(frozen=True, eq=False)
class Analysis:
    """The analysed workspace: syntax per file, symbols, resolutions, SI values, robots
    and all diagnostics (sorted)."""

    files: Mapping[str, FileSyntax]
    index: SymbolIndex
    resolved: Mapping[m.Ref, Symbol]
    values: Mapping[m.Quantity, object]
    robots: Mapping[str, m.UrdfRobot]
    diagnostics: tuple[Diagnostic, ...]
    timings: Mapping[str, float] = field(default_factory=dict)
    extras: Mapping[str, object] = field(default_factory=dict)   # results of checks (e.g. feasibility)
    by_path: Mapping[str, tuple[Diagnostic, ...]] = field(default_factory=dict)
    scope: frozenset[str] | None = None     # when set, decls() yields only these files' declarations

    def target(self, ref: m.Ref | None) -> m.Decl | None:
        sym = self.resolved.get(ref) if ref is not None else None
        return sym.element if sym is not None else None

    def value(self, q: m.Quantity | None):
        """The pint quantity (SI) of `q`, or None when its units did not resolve."""
        return self.values.get(q) if q is not None else None

    def si(self, q: m.Quantity | None) -> float | None:
        v = self.value(q)
        return float(v.magnitude) if v is not None else None

    def decls(self, cls: type[T], include_stdlib: bool = False) -> Iterator[T]:
        for path, fs in self.files.items():
            if path == STDLIB_PATH and not include_stdlib or self.scope is not None and path not in self.scope:
                continue
            for _, decl in fs.decls:
                if isinstance(decl, cls):
                    yield decl

    def lookup(self, qname: str, kind: str | None = None) -> m.Decl | None:
        for sym in self.index.by_qname.get(qname, ()):
            if kind is None or sym.kind == kind:
                return sym.element
        return None

    def diagnostics_for(self, path: str) -> list[Diagnostic]:
        return list(self.by_path.get(path, ()))

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity == ERROR]


def discover(roots: Sequence[str | os.PathLike], policy: PathPolicy | None = None) -> list[str]:
    """All .gddl files under the roots that their `.gddlignore` keeps (files are taken
    as they are), sorted (`workspace_files`); a symlinked file that resolves outside
    `policy`'s roots is left out."""
    return [f for f in workspace_files(roots) if policy is None or policy.inside(f)]


@lru_cache(maxsize=1)
def stdlib() -> FileSyntax:
    return parse_file(Path(STDLIB_PATH).read_text(encoding="utf-8"), STDLIB_PATH)


@lru_cache(maxsize=1)
def stdlib_units() -> Mapping[str, m.Decl]:
    """The standard library's unit declarations by symbol."""
    return MappingProxyType({d.name: d for _, d in stdlib().decls if d.kind == "unit"})


def unit_evaluator(analysis: "Analysis"):
    """A UnitEvaluator over `analysis`'s resolutions (for queries after the analysis)."""
    from .evaluate import UnitEvaluator
    return UnitEvaluator(analysis.target, stdlib_units())


def internal_error(where: str, path: str, err: BaseException) -> Diagnostic:
    tb = traceback.extract_tb(err.__traceback__)
    last = tb[-1] if tb else None
    at = f" at {Path(last.filename).name}:{last.lineno}" if last else ""
    return Diagnostic("internal-error", f"internal error in {where}: {type(err).__name__}: {err}{at} "
                      "(please report this)", Span(path, 0, 0, 0, 0, 0, 0))


def guarded(where: str, path: str, out: list[Diagnostic], fn: Callable[[], Iterable[Diagnostic] | None]):
    try:
        result = fn()
        if result is not None:
            out.extend(result)
    except Exception as err:  # a bug of ours: reported, never raised at the user
        out.append(internal_error(where, path, err))


def read_source(path: str) -> str:
    """A .gddl file's text: a regular file of at most 16 MB in UTF-8 (a BOM dropped),
    CRLF and CR line ends read as LF (parse_file reads a lone CR so too, for the server's
    texts). Raises Refused."""
    text = read_text(path, MAX_SOURCE_BYTES, "file")
    return text.replace("\r\n", "\n").replace("\r", "\n") if "\r" in text else text


def parse_sources(paths: Sequence[str], overlays: Mapping[str, str] | None = None,
                  cache: dict | None = None) -> tuple[list[FileSyntax], list[Diagnostic]]:
    """Read and parse files; `overlays` are unsaved editor texts by path; `cache` maps
    (path, text) to an earlier FileSyntax to reuse."""
    out, diags = [], []
    for path in paths:
        text = (overlays or {}).get(path)
        if text is None:
            try:
                text = read_source(path)
            except Refused as err:
                diags.append(Diagnostic("syntax-error", str(err), Span(path, 0, 0, 0, 0, 0, 0)))
                continue
        key = (path, text)
        fs = cache.get(key) if cache is not None else None
        if fs is None:
            try:
                fs = parse_file(text, path)
            except Exception as err:
                diags.append(internal_error("parsing", path, err))
                continue
            if cache is not None:
                cache[key] = fs
        out.append(fs)
    return out, diags


def analyze(roots: Sequence[str | os.PathLike] = (), overlays: Mapping[str, str] | None = None,
            files: Sequence[FileSyntax] | None = None, run_checks: bool = True,
            cache: dict | None = None, package_path: Sequence[str] = ()) -> Analysis:
    """Analyse the workspace under `roots` (plus any overlay paths), or given parsed files:
    a `Workspace` built in one update; `package_path` folders are searched first for the
    packages of `package://` URIs."""
    import time
    from .workspace import Workspace
    t0 = time.perf_counter()
    diags: list[Diagnostic] = []
    policy = PathPolicy.for_workspace([*roots, *(overlays or {})])
    if files is None:
        paths = sorted(set(discover(roots, policy)) | set(overlays or {}))
        parsed, diags = parse_sources(paths, overlays, cache)
    else:
        parsed = list(files)
    t1 = time.perf_counter()
    workspace = Workspace(run_checks=run_checks, policy=policy, package_path=package_path)
    result = workspace.update({f.path: f for f in parsed if f.path != STDLIB_PATH}).analysis
    timings = dict(result.timings)
    timings["parse"], timings["total"] = t1 - t0, timings["total"] + t1 - t0
    result = dataclasses.replace(result, timings=MappingProxyType(timings))
    return with_diagnostics(result, diags) if diags else result


def with_diagnostics(analysis: Analysis, extra: Sequence[Diagnostic]) -> Analysis:
    """`analysis` with more diagnostics (e.g. files that could not be read)."""
    by_path = {p: list(ds) for p, ds in analysis.by_path.items()}
    for d in extra:
        by_path.setdefault(d.span.path, []).append(d)
    by_path = {p: tuple(sorted(set(ds), key=Diagnostic.sort_key)) for p, ds in by_path.items()}
    every = tuple(d for p in sorted(by_path) for d in by_path[p])
    return dataclasses.replace(analysis, diagnostics=every, by_path=MappingProxyType(by_path))




def standard_quantity(text: str) -> tuple[float, tuple[int, ...]] | str:
    """A quantity written as in GDDL with the standard library's units (``0.2mm``,
    ``0.2 mm``, ``5 deg``, ``1 m.s^-1``): its SI magnitude and dimension vector, or why
    it cannot be read (for settings given outside a .gddl file: command-line flags,
    editor settings)."""
    import re
    from .evaluate import UnitEvaluator
    match = re.fullmatch(r"\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*([A-Za-z_][\w.^-]*)?\s*", text or "")
    if match is None:
        return f"'{text}' is not a quantity (a number and a unit, e.g. 0.2mm)"
    value, unit = float(match.group(1)), match.group(2) or ""
    if not math.isfinite(value):
        return f"'{text}' is not finite"
    decls = {d.name: d for _, d in stdlib().decls}
    evaluator = UnitEvaluator(lambda ref: decls.get(ref.text), stdlib_units())
    factor, dimension = 1.0, tuple(0 for _ in m.BASE_DIMENSIONS)
    from . import units as u
    for part in filter(None, unit.split(".")):
        symbol, _, power = part.partition("^")
        decl = stdlib_units().get(symbol)
        info = evaluator.unit(decl) if decl is not None else None
        if info is None or (power and not re.fullmatch(r"-?\d+", power)):
            return f"unknown unit '{part}' in '{text}'"
        exponent = int(power) if power else 1
        factor *= info[0] ** exponent
        dimension = u.add(dimension, info[1], exponent)
    return value * factor, dimension
