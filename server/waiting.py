"""Bounded waits that never swallow a cancellation.

`asyncio.wait_for` on Python 3.11 returns the awaited result when the caller is cancelled
in the same loop iteration as the awaited thing finishes, dropping the cancellation
(CPython gh-86296, fixed in 3.12). A cancelled plan command then went on and started a
planner job that nothing stopped. `asyncio.wait` raises in the cancelled caller always.
"""
from __future__ import annotations

import asyncio
from typing import Awaitable


async def wait_at_most(awaitable: Awaitable, seconds: float) -> bool:
    """Wait up to `seconds` for `awaitable`; True when it finished (its exception, if
    any, is raised), False when the time ran out (it is then cancelled)."""
    future = asyncio.ensure_future(awaitable)
    try:
        done, _ = await asyncio.wait({future}, timeout=max(0.0, seconds))
    except asyncio.CancelledError:
        future.cancel()
        raise
    if not done:
        future.cancel()
        return False
    future.result()
    return True
