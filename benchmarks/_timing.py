"""Timing helpers the benchmarks share (import as ``from _timing import ...``: a benchmark
run as ``python benchmarks/NAME.py`` has ``benchmarks/`` first on its path)."""

from __future__ import annotations

import time
from typing import Callable


def min_cpu(fn: Callable[[], object], repeat: int) -> float:
    """Smallest process CPU time of ``repeat`` calls of ``fn`` after one warm-up call.

    The warm-up takes numba's dispatch and the caches out of the figure; the minimum
    is the run least disturbed by the other load of a shared machine.

    Parameters
    ----------
    fn : callable
        Called with no arguments; its result is discarded.
    repeat : int
        Timed calls, at least 1.

    Returns
    -------
    float
        Seconds of CPU time (``time.process_time``) of the fastest timed call.
    """
    fn()
    ts = []
    for _ in range(repeat):
        t = time.process_time()
        fn()
        ts.append(time.process_time() - t)
    return float(min(ts))
