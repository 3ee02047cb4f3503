"""`wait_at_most`: bounded, and a cancellation that arrives as the awaited thing finishes
reaches the caller (asyncio.wait_for on Python 3.11 drops it: a cancelled plan ran on)."""
from __future__ import annotations

import asyncio

import pytest

from server.waiting import wait_at_most


def test_a_cancellation_at_the_moment_the_wait_ends_is_kept():
    async def main():
        event, went_on = asyncio.Event(), []

        async def body():
            await wait_at_most(event.wait(), 10)
            went_on.append(True)

        task = asyncio.ensure_future(body())
        await asyncio.sleep(0.01)
        event.set()
        task.cancel()
        with pytest.raises(asyncio.CancelledError):
            await task
        return went_on
    assert asyncio.run(main()) == []


def test_the_wait_is_bounded_and_says_whether_it_finished():
    async def main():
        never = asyncio.Event()
        slow = asyncio.ensure_future(never.wait())
        timed_out = await wait_at_most(slow, 0.05)
        await asyncio.sleep(0)
        done = await wait_at_most(asyncio.sleep(0.01, "x"), 5)
        return timed_out, slow.cancelled(), done
    assert asyncio.run(main()) == (False, True, True)


def test_the_awaited_exception_is_raised():
    async def fails():
        raise ValueError("bad")
    with pytest.raises(ValueError):
        asyncio.run(wait_at_most(fails(), 1))
