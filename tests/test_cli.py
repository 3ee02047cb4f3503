"""`gddl check`: output formats and exit codes."""
from __future__ import annotations

import json
import subprocess
import sys

from gddl_cli.main import main

from .conftest import SPRAY_WORKSPACE


def test_check_text_format_and_exit_code(tmp_path, capsys):
    (tmp_path / "a.gddl").write_text("x: Frame(p, [o])\ny: Point\n", encoding="utf-8")
    assert main(["check", str(tmp_path)]) == 1
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 2
    assert out[0].endswith("a.gddl:1:10: error[unresolved-reference]: unknown point 'p'")


def test_check_json_format(tmp_path, capsys):
    (tmp_path / "a.gddl").write_text("y: Point\nx: Frame(y, [o])\n", encoding="utf-8")
    assert main(["check", "--format", "json", str(tmp_path)]) == 1
    data = json.loads(capsys.readouterr().out)
    assert data == [{"path": str((tmp_path / "a.gddl").resolve()), "line": 2, "column": 13, "end_line": 2,
                     "end_column": 16, "severity": "error", "code": "unresolved-reference",
                     "message": "unknown orientation frame '[o]'", "related": []}]


def test_clean_file_exits_zero(tmp_path, capsys):
    (tmp_path / "a.gddl").write_text("y: Point\n", encoding="utf-8")
    assert main(["check", str(tmp_path)]) == 0


def test_usage_errors_exit_two(tmp_path):
    assert main(["check", str(tmp_path / "nope")]) == 2
    assert main([]) == 2
    assert main(["check", "--format", "xml", str(tmp_path)]) == 2


def test_console_script_runs_on_the_example():
    run = subprocess.run([sys.executable, "-m", "gddl_cli", "check", *map(str, SPRAY_WORKSPACE)],
                         capture_output=True, text=True)
    assert "Traceback" not in run.stderr
    assert "11 file(s) checked" in run.stderr
