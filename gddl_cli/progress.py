"""Progress of a long command on stderr: a bar on a terminal, plain lines elsewhere.

``progress_reporter(label, unit, quiet=...)`` gives a context manager whose ``update(done,
total)`` is the ``progress`` callback of ``planner.plan.plan`` and of the batch runner.

* On a terminal (stderr is a TTY): a ``rich`` progress bar with the counts, the rate
  (units per second) and the time elapsed and remaining, redrawn in place.
* Otherwise (a pipe, a file, CI logs): one line at every further 10 % and at most every
  ``PLAIN_INTERVAL`` seconds in between, and one at the end:
  ``gddl plan: 30/60 samples (50%), 12.4 samples/s, about 2 s left``.
* ``quiet``: nothing.

Stdout is left alone (it carries the results); only when it is the terminal too are its
lines printed above the bar, so that the bar stays whole.
"""
from __future__ import annotations

import sys
import time
from typing import IO

PLAIN_INTERVAL = 5.0     # s between plain lines when 10 % take longer
PLAIN_STEP = 0.1         # a plain line at every further tenth


class _Silent:
    def update(self, done: int, total: int) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        pass


class _Lines:
    """Plain progress lines (see module docstring)."""

    def __init__(self, label: str, unit: str, stream: IO[str]) -> None:
        self.label, self.unit, self.stream = label, unit, stream
        self.start = time.monotonic()
        self.last_time = self.start
        self.last_step = 0
        self.last_done = -1

    def update(self, done: int, total: int) -> None:
        now = time.monotonic()
        step = int(done / total / PLAIN_STEP + 1e-9) if total else 10
        if done == self.last_done or not (step > self.last_step or now - self.last_time >= PLAIN_INTERVAL
                                          or done >= total):
            return
        self.last_step, self.last_time, self.last_done = step, now, done
        elapsed = now - self.start
        rate = done / elapsed if elapsed > 0 else 0.0
        line = f"{self.label}: {done}/{total} {self.unit} ({100 * done / total if total else 100:.0f}%)"
        if rate > 0:
            line += f", {rate:.1f} {self.unit}/s"
            left = (total - done) / rate
            line += f", about {left:.0f} s left" if done < total else f", {elapsed:.1f} s"
        print(line, file=self.stream, flush=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        pass


class _Bar:
    """A rich progress bar on a terminal."""

    def __init__(self, label: str, unit: str, stream: IO[str]) -> None:
        from rich.console import Console
        from rich.progress import (BarColumn, MofNCompleteColumn, Progress, ProgressColumn, TaskProgressColumn,
                                   TextColumn, TimeElapsedColumn, TimeRemainingColumn)
        from rich.text import Text

        class Rate(ProgressColumn):
            def render(self, task) -> Text:
                speed = task.finished_speed or task.speed
                return Text(f"{speed:.1f} {unit}/s" if speed else f"- {unit}/s")

        self.unit = unit
        self.bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                            TextColumn(unit), TaskProgressColumn(), Rate(), TimeElapsedColumn(),
                            TextColumn("ETA"), TimeRemainingColumn(),
                            console=Console(file=stream), transient=False,
                            redirect_stdout=_is_tty(sys.stdout), redirect_stderr=False)
        self.task = self.bar.add_task(label, total=None)

    def update(self, done: int, total: int) -> None:
        self.bar.update(self.task, completed=done, total=total)

    def __enter__(self):
        self.bar.start()
        return self

    def __exit__(self, *exc) -> None:
        self.bar.stop()


def progress_reporter(label: str, unit: str = "samples", quiet: bool = False, stream: IO[str] | None = None):
    """The reporter for ``stream`` (default stderr): silent, a bar or lines."""
    stream = sys.stderr if stream is None else stream
    if quiet:
        return _Silent()
    return _Bar(label, unit, stream) if _is_tty(stream) else _Lines(label, unit, stream)


def _is_tty(stream) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):
        return False
