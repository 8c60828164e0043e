"""The one timing rule the benchmarks share: the best of several runs (on a shared machine the
least disturbed run is the closest to the code's own cost)."""

from __future__ import annotations

import time
from collections.abc import Callable


def best(fn: Callable[[], object], runs: int, warm_up: bool = False,
         clock: Callable[[], float] = time.perf_counter) -> float:
    """Best time of `runs` calls of `fn`, in seconds (one untimed call first if asked); wall
    time unless `clock` says otherwise (time.process_time: this process's CPU time)."""
    if warm_up:
        fn()
    times = []
    for _ in range(runs):
        start = clock()
        fn()
        times.append(clock() - start)
    return min(times)
