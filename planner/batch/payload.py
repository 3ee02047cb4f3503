"""A built ``Problem`` as bytes that travel to a worker, and back into a ``Problem`` there.

Workers need no shared file system and read no file: the problem (object and hand
geometry, meshes included, the analysed model its criteria look up) is pickled on the
client as any copy of it is (``Problem.__reduce__`` sends a portable analysis; FCL
geometry and objects travel as what built them, ``planner.collision``), so a worker's
queries are those of the client.

A worker must run the same ``gddl`` version as the client (classes travel by name).
"""
from __future__ import annotations

import hashlib
import pickle
import threading

from planner.problem.model import Problem


def dump_problem(problem: Problem) -> bytes:
    """``problem`` as bytes for ``load_problem`` (a few hundred kB for the examples)."""
    return pickle.dumps(problem, protocol=pickle.HIGHEST_PROTOCOL)


def digest(data: bytes) -> str:
    """The key of a payload: its SHA-256, hex."""
    return hashlib.sha256(data).hexdigest()


_CACHE: dict[str, Problem] = {}     # this process's problems by payload digest, newest last
_CACHE_SIZE = 4
_LOCK = threading.Lock()            # a Dask worker may run tasks in several threads


def load_problem(data: bytes, key: str | None = None) -> Problem:
    """The problem of ``dump_problem`` bytes, unpickled once per process and key."""
    key = key or digest(data)
    with _LOCK:
        problem = _CACHE.pop(key, None)
        if problem is None:
            problem = pickle.loads(data)
            if not isinstance(problem, Problem):
                raise TypeError(f"the payload is a {type(problem).__name__}, not a Problem")
        _CACHE[key] = problem
        while len(_CACHE) > _CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
    return problem
