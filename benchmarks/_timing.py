"""Wall-clock timing shared by the benchmark scripts (run as ``python benchmarks/bench_*.py``)."""

import time


def timed(func):
    """(seconds, result) of one call of ``func()``."""
    start = time.perf_counter()
    result = func()
    return time.perf_counter() - start, result


def best_of(repeats, func):
    """(fastest seconds, last result) over ``repeats`` calls of ``func()``."""
    times = []
    for _ in range(repeats):
        seconds, result = timed(func)
        times.append(seconds)
    return min(times), result
