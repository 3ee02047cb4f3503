"""Chunks of one plan's samples on several processes: the calling process and
``workers - 1`` children, forked or spawned.

* **The problem travels once.**  Each child gets the built problem and every chunk when
  it starts: inherited when forked, pickled when spawned (``Problem.__reduce__``).  No
  child analyses the workspace or reads a file.
* **Work goes to whoever is free.**  A chunk is claimed through a shared counter by
  the calling process or by a child, so a child that starts late (spawn imports numpy,
  scipy and FCL, about a second) takes fewer chunks instead of delaying the plan.
* **Nothing is lost.**  Each claim records its claimant; the chunks of a child that
  died, or whose chunk raised, run in the calling process (which then raises what the
  serial plan would).
* **One BLAS thread per process** while a plan runs on several (``threadpoolctl``).
* Results come back as ``(graded, failures, stats, count)`` per chunk, in the order
  they finish; the caller ranks them (a total order), so the plan is the serial one.
"""
from __future__ import annotations

import multiprocessing
import queue
import threading
from typing import Callable, Iterator, Sequence

from threadpoolctl import threadpool_limits

Chunk = Sequence            # of planner.plan._Job
Outcome = tuple[list, list, dict, int]
_WAIT = 0.05                # s between liveness checks while waiting for children
_MINE = 0                   # claimant id of the calling process; children are 1, 2, ...


def run_chunks(make_runner: Callable[[], object], run_chunk: Callable[[object, Chunk], Outcome],
               chunks: Sequence[Chunk], workers: int, context: str | None,
               run_here: Callable[[Chunk], Outcome]) -> Iterator[Outcome]:
    """Outcomes of every chunk (module docstring).  A child calls ``make_runner()`` once
    (picklable: it carries the problem) and ``run_chunk(runner, chunk)`` per chunk;
    ``run_here`` runs a chunk in this process.  Closing the iterator early
    (cancellation) terminates the children."""
    ctx = multiprocessing.get_context(context)
    counter = ctx.Value("i", 0)
    claims = ctx.Array("i", [-1] * len(chunks))
    results = ctx.Queue()
    children = [ctx.Process(target=_child, args=(k + 1, make_runner, run_chunk, list(chunks), counter,
                                                 claims, results), daemon=True)
                for k in range(max(0, min(workers - 1, len(chunks) - 1)))]
    done: set[int] = set()
    started = []
    # One BLAS thread per process: OpenBLAS's own threads on top of the processes
    # oversubscribe the cores and spin (twice the CPU time for the same work).
    limits = threadpool_limits(limits=1, user_api="blas")
    # A spawned child reads its arguments (the pickled problem, ~200 kB) only once its
    # interpreter has imported the planner, so start() blocks on the full pipe for most
    # of a second: start spawned children from a thread and plan meanwhile.  Forked
    # children start at once, and forking beside a running thread could copy a held lock.
    starter = threading.Thread(target=_start, args=(children, started), daemon=True)
    try:
        if ctx.get_start_method() == "fork":
            _start(children, started)
        else:
            starter.start()
        while True:
            k = _claim(counter, claims, len(chunks), _MINE)
            if k is None:
                break
            done.add(k)
            yield run_here(chunks[k])
            yield from _collect(results, done, block=False, chunks=chunks, run_here=run_here)
        while len(done) < len(chunks):
            yield from _collect(results, done, block=True, chunks=chunks, run_here=run_here)
            lost = [k for k in range(len(chunks)) if k not in done and _lost(claims[k], children)]
            for k in lost:
                done.add(k)
                yield run_here(chunks[k])
    finally:
        if starter.is_alive():
            starter.join()
        for child in started:
            if child.is_alive():
                child.terminate()
            child.join(timeout=5)
        results.close()
        limits.restore_original_limits()


def _start(children, started: list) -> None:
    for child in children:
        child.start()
        started.append(child)


def _claim(counter, claims, n: int, who: int) -> int | None:
    with counter.get_lock():
        k = counter.value
        if k >= n:
            return None
        counter.value = k + 1
        claims[k] = who
        return k


def _lost(claimant: int, children) -> bool:
    """Whether a claimed, unfinished chunk will never come back: its child has ended."""
    return claimant > 0 and not children[claimant - 1].is_alive()


def _collect(results, done: set[int], block: bool, chunks, run_here) -> Iterator[Outcome]:
    """The finished chunks in ``results``; a chunk that raised in a child runs here."""
    while True:
        try:
            message = results.get(timeout=_WAIT) if block else results.get_nowait()
        except queue.Empty:
            return
        block = False
        kind, k, payload = message
        if k in done:
            continue
        done.add(k)
        yield run_here(chunks[k]) if kind == "error" else payload


def _child(who: int, make_runner, run_chunk, chunks, counter, claims, results) -> None:
    threadpool_limits(limits=1, user_api="blas")
    runner = make_runner()
    while True:
        k = _claim(counter, claims, len(chunks), who)
        if k is None:
            return
        try:
            results.put(("done", k, run_chunk(runner, chunks[k])))
        except Exception as error:       # the calling process runs the chunk again and raises it
            results.put(("error", k, repr(error)))
