"""A built ``Problem`` as bytes that travel to a worker, and back into a ``Problem`` there.

Workers need no shared file system and read no file: the problem (object and hand
geometry, meshes included, the analysed model its criteria look up) is pickled on the
client.  FCL objects cannot be pickled, so each ``Geometry`` travels as what built it
(kind and dimensions, or a mesh's vertices and faces) and each ``CollisionObject`` as
its geometry and pose; the worker rebuilds them with ``planner.collision``'s own
constructors, so its queries are those of the client.  Pickle's memo keeps a geometry
shared by several objects shared (one BVH per mesh, as on the client).

A worker must run the same ``gddl`` version as the client (classes travel by name).
"""
from __future__ import annotations

import hashlib
import io
import pickle
import threading
from types import MappingProxyType

from planner import collision as col
from planner.problem.model import Problem

_PRIMITIVES = {"box": lambda d: col.box(d), "sphere": lambda d: col.sphere(*d),
               "cylinder": lambda d: col.cylinder(*d), "cone": lambda d: col.cone(*d)}


def _geometry(kind: str, dimensions: tuple[float, ...], vertices, faces) -> col.Geometry:
    if kind == "mesh":
        return col.mesh(vertices, faces)
    return _PRIMITIVES[kind](dimensions)


def _proxy(items: dict) -> MappingProxyType:
    return MappingProxyType(items)


class _Pickler(pickle.Pickler):
    def reducer_override(self, obj):
        if isinstance(obj, col.Geometry):
            return _geometry, (obj.kind, obj.dimensions, obj._vertices, obj._faces)
        if isinstance(obj, col.CollisionObject):
            return col.collision_object, (obj.geometry, obj.pose)
        if isinstance(obj, MappingProxyType):
            return _proxy, (dict(obj),)
        return NotImplemented


def dump_problem(problem: Problem) -> bytes:
    """``problem`` as bytes for ``load_problem`` (a few hundred kB for the examples)."""
    buffer = io.BytesIO()
    _Pickler(buffer, protocol=pickle.HIGHEST_PROTOCOL).dump(problem)
    return buffer.getvalue()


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
