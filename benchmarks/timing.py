"""Shared by the benchmark scripts: best-of-N timing and the target verdict."""

from __future__ import annotations

import time
from collections.abc import Callable


def best(fn: Callable[[], object], repeats: int = 3,
         clock: Callable[[], float] = time.perf_counter) -> float:
    """Seconds of the fastest of ``repeats`` runs: the least disturbed by a busy machine.

    ``clock=time.process_time`` gives CPU seconds: on a shared machine, time spent
    waiting for a core is not ours.
    """
    times = []
    for _ in range(repeats):
        start = clock()
        fn()
        times.append(clock() - start)
    return min(times)


def verdict(ok: bool) -> str:
    return "met" if ok else "NOT met"
