"""The samples of one plan as chunks of jobs, and the task that runs a chunk on a worker.

A plan's jobs are exactly ``planner.plan.sample_jobs(problem, samples, seed)``, cut in
consecutive chunks; each chunk runs with ``planner.plan.run_jobs`` and the chunks'
grasps are ranked together, so the result is that of ``plan`` with the same samples and
seed, however many chunks and workers there are.
"""
from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from typing import Sequence

from planner.batch.payload import load_problem
from planner.plan import new_runner, run_jobs
from planner.results.result import GraspResult, SampleFailure
from planner.settings import Settings

MIN_CHUNK = 2       # samples per task at least: a task costs a few ms of scheduling
MAX_CHUNK = 25      # and at most: a killed worker loses at most this much work
TASKS_PER_WORKER = 4
RUNNERS = 4         # runners kept per worker thread, newest last
_THREAD = threading.local()     # a Dask worker may run tasks in several threads; a runner is not thread-safe


@dataclass(frozen=True)
class ChunkResult:
    """What one chunk gave: the plan's ``key``, its (sample index, unranked grasp) pairs,
    its failures, its stage timings and counts (``run_jobs`` stats) and its size."""

    key: str
    graded: tuple[tuple[int, GraspResult], ...]
    failures: tuple[SampleFailure, ...]
    stats: dict[str, float]
    count: int


def chunk_size(samples: int, workers: int) -> int:
    """Samples per task: about ``TASKS_PER_WORKER`` tasks per worker for one plan (so a
    large plan spreads over every worker), within [MIN_CHUNK, MAX_CHUNK]."""
    return max(MIN_CHUNK, min(MAX_CHUNK, math.ceil(samples / max(1, workers * TASKS_PER_WORKER))))


def split(jobs: Sequence, size: int) -> list[list]:
    """``jobs`` in consecutive chunks of ``size`` (the last one shorter)."""
    return [list(jobs[i:i + size]) for i in range(0, len(jobs), size)]


def run_chunk(key: str, payload: bytes, settings: Settings, jobs: list) -> ChunkResult:
    """Run ``jobs`` of the problem in ``payload`` (``payload.dump_problem`` bytes with
    digest ``key``) in this process; the problem is unpickled once per process."""
    problem = load_problem(payload, key)
    graded, failures, stats = run_jobs(problem, settings, jobs, runner=_runner(key, problem, settings))
    return ChunkResult(key, tuple(graded), tuple(failures), dict(stats), len(jobs))


def _runner(key: str, problem, settings: Settings):
    """This thread's runner for the problem with payload digest ``key`` and ``settings``:
    made once, so the simulator's setup is not paid again for every chunk (it cost about
    as much as the samples of a 2-sample chunk)."""
    runners = getattr(_THREAD, "runners", None)
    if runners is None:
        runners = _THREAD.runners = {}
    runner = runners.pop((key, settings), None)
    if runner is None or runner.problem is not problem:
        runner = new_runner(problem, settings)
    runners[(key, settings)] = runner
    while len(runners) > RUNNERS:
        runners.pop(next(iter(runners)))
    return runner
