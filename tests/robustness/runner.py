"""Run `gddl` command lines in one process under an audit hook: `python runner.py CASES.json
RESULTS.json`. CASES is a list of {"name", "argv", "cwd"}; GDDL_FORBIDDEN (os.pathsep
separated) lists files and folders that must never be opened. Each case runs under a
SIGALRM timeout; the result records its exit code, its output, whether an exception
escaped (a traceback) and every forbidden open the audit hook saw."""
from __future__ import annotations

import contextlib
import io
import json
import os
import signal
import sys
import traceback

CASE_SECONDS = 60
FORBIDDEN = [os.path.realpath(p) for p in os.environ.get("GDDL_FORBIDDEN", "").split(os.pathsep) if p]
opened: list[str] = []


def _hook(event: str, args) -> None:
    if event != "open" or not args or isinstance(args[0], int) or args[0] is None:
        return
    try:
        real = os.path.realpath(os.fsdecode(args[0]))
    except (TypeError, ValueError):
        return
    if any(real == f or real.startswith(f + os.sep) for f in FORBIDDEN):
        opened.append(real)


class Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise Timeout()


def run_case(case: dict) -> dict:
    from gddl_cli.main import main
    out, err = io.StringIO(), io.StringIO()
    opened.clear()
    code, escaped = None, None
    os.chdir(case.get("cwd") or os.getcwd())
    signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(CASE_SECONDS)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            code = main(case["argv"])
    except Timeout:
        escaped = "timeout"
    except BaseException:     # what a user would have seen as a traceback
        escaped = traceback.format_exc()
    finally:
        signal.alarm(0)
    return {"name": case["name"], "code": code, "out": out.getvalue(), "err": err.getvalue(),
            "escaped": escaped, "opened": sorted(set(opened))}


def main() -> None:
    cases = json.loads(open(sys.argv[1], encoding="utf-8").read())
    sys.addaudithook(_hook)
    results = [run_case(c) for c in cases]
    with open(sys.argv[2], "w", encoding="utf-8") as f:
        json.dump(results, f)


if __name__ == "__main__":
    main()
