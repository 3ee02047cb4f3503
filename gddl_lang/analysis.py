"""`analyze`: a workspace of .gddl files (and the URDF files they import) to a semantic
model plus diagnostics. Never raises on user input: a crash inside a phase or a check
becomes one `internal-error` diagnostic.
"""
from __future__ import annotations

import os
import traceback
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType
from typing import Callable, Iterable, Iterator, Mapping, Sequence, TypeVar

from . import model as m
from .binder import STDLIB_NAMESPACE, Binder, Symbol, SymbolIndex, file_scope
from .diagnostics import ERROR, Diagnostic, Related
from .evaluate import UnitEvaluator, evaluate
from .source import FileSyntax, parse_file
from .span import Span
from .urdf import load as load_urdf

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
            if path == STDLIB_PATH and not include_stdlib:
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
        return [d for d in self.diagnostics if d.span.path == path]

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity == ERROR]


def discover(roots: Sequence[str | os.PathLike]) -> list[str]:
    """All .gddl files under the roots (files are taken as they are), sorted."""
    found = set()
    for root in roots:
        p = Path(root)
        if p.is_dir():
            found.update(str(f.resolve()) for f in p.rglob("*.gddl") if f.is_file())
        elif p.suffix == ".gddl" or p.is_file():
            found.add(str(p.resolve()))
    return sorted(found)


@lru_cache(maxsize=1)
def stdlib() -> FileSyntax:
    return parse_file(Path(STDLIB_PATH).read_text(encoding="utf-8"), STDLIB_PATH)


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


def parse_sources(paths: Sequence[str], overlays: Mapping[str, str] | None = None,
                  cache: dict | None = None) -> tuple[list[FileSyntax], list[Diagnostic]]:
    """Read and parse files; `overlays` are unsaved editor texts by path; `cache` maps
    (path, text) to an earlier FileSyntax to reuse."""
    out, diags = [], []
    for path in paths:
        text = (overlays or {}).get(path)
        if text is None:
            try:
                text = Path(path).read_text(encoding="utf-8")
            except (OSError, UnicodeDecodeError) as err:
                diags.append(Diagnostic("syntax-error", f"cannot read '{path}': {err}", Span(path, 0, 0, 0, 0, 0, 0)))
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
            cache: dict | None = None) -> Analysis:
    """Analyse the workspace under `roots` (plus any overlay paths), or given parsed files."""
    import time
    t0 = time.perf_counter()
    diags: list[Diagnostic] = []
    if files is None:
        paths = sorted(set(discover(roots)) | set(overlays or {}))
        parsed, diags = parse_sources(paths, overlays, cache)
    else:
        parsed = list(files)
    t1 = time.perf_counter()
    all_files = [stdlib()] + [f for f in parsed if f.path != STDLIB_PATH]
    for fs in all_files:
        diags.extend(fs.diagnostics)
    index = SymbolIndex()
    robots: dict[str, m.UrdfRobot] = {}
    for fs in all_files:
        guarded("indexing", fs.path, diags, lambda fs=fs: _index_file(fs, index, robots))
    for first, second in index.duplicates:
        diags.append(Diagnostic(
            "duplicate-declaration", f"'{second.qname}' is declared more than once",
            second.element.name_span, related=(Related(first.element.name_span, "first declared here"),)))
    binder = Binder(index)
    resolved: dict[m.Ref, Symbol] = {}
    for fs in all_files:
        guarded("name resolution", fs.path, diags, lambda fs=fs: _bind_file(fs, binder, resolved))
    t2 = time.perf_counter()
    values: dict[m.Quantity, object] = {}
    std_units = {d.name: d for ns, d in stdlib().decls if d.kind == "unit"}
    evaluator = UnitEvaluator(lambda r: resolved[r].element if r in resolved else None, std_units)
    for fs in all_files:
        guarded("unit evaluation", fs.path, diags, lambda fs=fs: _evaluate_file(fs, evaluator, values, diags))
    diags.extend(evaluator.diagnostics)
    t3 = time.perf_counter()
    analysis = Analysis(MappingProxyType({f.path: f for f in all_files}), index, MappingProxyType(resolved),
                        MappingProxyType(values), MappingProxyType(robots), ())
    extras: dict[str, object] = {}
    if run_checks:
        from .checks import run_checks as run
        diags.extend(run(analysis, extras))
    t4 = time.perf_counter()
    diags = sorted(set(diags), key=Diagnostic.sort_key)
    timings = {"parse": t1 - t0, "bind": t2 - t1, "units": t3 - t2, "checks": t4 - t3, "total": t4 - t0}
    return Analysis(analysis.files, index, analysis.resolved, analysis.values, analysis.robots,
                    tuple(diags), MappingProxyType(timings), MappingProxyType(extras))


def _evaluate_file(fs: FileSyntax, evaluator: UnitEvaluator, values: dict, diags: list) -> None:
    for _, decl in fs.decls:       # every unit once, so cycles show where they are declared
        if decl.kind == "unit":
            evaluator.unit(decl)
    evaluate(fs.quantities, evaluator, values, diags)


def _index_file(fs: FileSyntax, index: SymbolIndex, robots: dict[str, m.UrdfRobot]) -> list[Diagnostic]:
    out = []
    for namespace, decl in fs.decls:
        if namespace:
            index.add_namespace(namespace)
        index.add(decl, fs.path, namespace)
    for imp in fs.imports:
        if imp.path is None:
            continue
        urdf_path = str((Path(fs.path).parent / imp.path).resolve())
        result = load_urdf(urdf_path)
        for p in result.problems:
            related = ()
            if p.line:
                line = p.line - 1
                related = (Related(Span(urdf_path, 0, 0, line, 0, line, 0), p.message),)
            where = f"{imp.path}:{p.line}: " if p.line else ""
            out.append(Diagnostic(p.code, f"{where}{p.message}", imp.span, related=related))
        robot = result.robot
        if robot is not None and robots.get(robot.name) is not robot:
            if robot.name not in robots:
                robots[robot.name] = robot
            index.add(robot, urdf_path, "")
    return out


def _bind_file(fs: FileSyntax, binder: Binder, resolved: dict[m.Ref, Symbol]) -> list[Diagnostic]:
    out = []
    scope = file_scope(fs)
    for imp in fs.imports:
        d = binder.check_import(imp)
        if d is not None:
            out.append(d)
    for use in fs.refs:
        sym, diag = binder.resolve(use, scope)
        if sym is not None:
            resolved[use.ref] = sym
        elif diag is not None:
            out.append(diag)
    return out
