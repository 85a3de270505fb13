"""Blocks worked on every core and handed back in order.

numpy lets go of Python's lock inside its loops, so threads turn and print two
blocks of a long export at once on two cores. At most a few blocks are in
flight, so memory stays a few blocks' worth whatever the length.
"""

from __future__ import annotations

import functools
import os
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

Item = TypeVar("Item")
Result = TypeVar("Result")


def cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


@functools.cache
def _pool() -> ThreadPoolExecutor:
    return ThreadPoolExecutor(max_workers=cores(), thread_name_prefix="arms-animation")


def in_order(work: Callable[[Item], Result], items: Iterable[Item]) -> Iterator[Result]:
    """``work(item)`` for each item, on every core, yielded in the items' order (at most
    one more item in flight than there are cores). An error in ``work`` is raised here,
    at its item."""
    workers = cores()
    if workers == 1:
        yield from map(work, items)
        return
    pending: deque = deque()
    try:
        for item in items:
            pending.append(_pool().submit(work, item))
            if len(pending) > workers:
                yield pending.popleft().result()
        while pending:
            yield pending.popleft().result()
    finally:
        for future in pending:
            future.cancel()
