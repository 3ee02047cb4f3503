"""`gddl` command line: `check` (diagnostics), with `plan` and `format` added by the
planner and formatter. Exit codes: 0 no errors, 1 errors, 2 usage errors."""
from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Sequence

from .analysis import analyze
from .diagnostics import ERROR, Diagnostic


def _display_path(path: str) -> str:
    try:
        return os.path.relpath(path)
    except ValueError:
        return path


def format_text(d: Diagnostic) -> str:
    s = d.span
    return f"{_display_path(s.path)}:{s.line + 1}:{s.col + 1}: {d.severity}[{d.code}]: {d.message}"


def as_json(d: Diagnostic) -> dict:
    s = d.span
    return {"path": s.path, "line": s.line + 1, "column": s.col + 1, "end_line": s.end_line + 1,
            "end_column": s.end_col + 1, "severity": d.severity, "code": d.code, "message": d.message,
            "related": [{"path": r.span.path, "line": r.span.line + 1, "column": r.span.col + 1,
                         "message": r.message} for r in d.related]}


def cmd_check(args) -> int:
    missing = [p for p in args.paths if not Path(p).exists()]
    if missing:
        print(f"gddl check: no such file or folder: {', '.join(missing)}", file=sys.stderr)
        return 2
    analysis = analyze(args.paths, package_path=package_path(args))
    diags = list(analysis.diagnostics)
    if args.format == "json":
        json.dump([as_json(d) for d in diags], sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        for d in diags:
            print(format_text(d))
            for r in d.related:
                print(f"    {_display_path(r.span.path)}:{r.span.line + 1}:{r.span.col + 1}: note: {r.message}")
        errors = sum(d.severity == ERROR for d in diags)
        files = sum(1 for p in analysis.files if not p.endswith("stdlib/units.gddl"))
        print(f"{files} file(s) checked: {errors} error(s), {len(diags) - errors} other diagnostic(s)",
              file=sys.stderr)
    return 1 if any(d.severity == ERROR for d in diags) else 0


def add_package_path_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--package-path", action="append", default=[], metavar="FOLDERS",
                        help="folders searched first for the packages of package:// URIs (repeat the "
                             f"option or separate folders with '{os.pathsep}'); then ROS_PACKAGE_PATH, "
                             "then the folders above each URDF")


def package_path(args) -> tuple[str, ...]:
    """The --package-path folders, absolute, in order."""
    return tuple(str(Path(p).resolve()) for entry in getattr(args, "package_path", None) or ()
                 for p in entry.split(os.pathsep) if p)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="gddl", description="GDDL tools: check, plan and format grasp domain definitions")
    sub = parser.add_subparsers(dest="command", required=True)
    check = sub.add_parser("check", help="analyse .gddl files or folders and print diagnostics")
    check.add_argument("paths", nargs="+", help=".gddl files or folders (every .gddl file under them)")
    check.add_argument("--format", choices=("text", "json"), default="text")
    add_package_path_argument(check)
    check.set_defaults(func=cmd_check)
    for extension in _extensions():
        extension(sub)
    return parser


def _extensions():
    """Subcommands registered by other parts (plan, format) when they are present."""
    out = []
    try:
        from .formatter import register as register_format
        out.append(register_format)
    except ImportError:
        pass
    try:
        from planner.cli import register as register_plan
        out.append(register_plan)
    except ImportError:
        pass
    try:
        from gddl_cli.batch import add_parser as register_batch
        out.append(register_batch)
    except ImportError:
        pass
    return out


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exit_:
        return int(exit_.code or 0) and 2
    try:
        return args.func(args)
    except BrokenPipeError:         # `gddl check ... | head`: the reader has gone; end quietly
        try:
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return 2
    except KeyboardInterrupt:
        print(f"gddl {args.command}: interrupted", file=sys.stderr)
        return 2
    except Exception as err:        # a bug of ours: one line, never a traceback
        print(f"gddl {args.command}: internal error: {type(err).__name__}: {err} (please report this)",
              file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
