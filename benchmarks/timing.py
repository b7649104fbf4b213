"""Shared timing helper of the benchmarks."""

import time


def best_time(fn, repeats=3):
    """Best wall time of `repeats` calls of fn, after one warm-up call (compiles)."""
    fn()
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)
