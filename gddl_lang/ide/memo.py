"""Per-object caches: an index built once for a FileSyntax or an Analysis and kept while
that object lives (the analysis replaces them on every edit, so nothing goes stale)."""
from __future__ import annotations

import weakref
from typing import Callable, TypeVar

K = TypeVar("K")
V = TypeVar("V")


def per_object(build: Callable[[K], V]) -> Callable[[K], V]:
    """`build(obj)`, computed on first use for each `obj` and cached by weak reference."""
    cache: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()

    def get(obj: K) -> V:
        value = cache.get(obj)
        if value is None:
            value = build(obj)
            cache[obj] = value
        return value
    get.__doc__ = build.__doc__
    return get
