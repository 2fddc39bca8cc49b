"""Parallel map over parameter values with a progress bar.

:func:`parallel_map` runs ``func`` on every item, serially or on any
:class:`concurrent.futures.Executor` (a process pool for CPU-bound model runs; threads, dask's
executor, …), and returns the results in the order of the items whatever the order of completion.
With a process pool, ``func`` and the items must be picklable: a module-level function, or a
:func:`functools.partial` of one.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from concurrent.futures import Executor, as_completed
from typing import TypeVar

from tqdm import tqdm

Item = TypeVar("Item")
Result = TypeVar("Result")


def parallel_map(
    func: Callable[[Item], Result],
    items: Iterable[Item],
    executor: Executor | None = None,
    progress: bool = True,
    desc: str | None = None,
) -> list[Result]:
    """``[func(x) for x in items]``, optionally on an executor, with a tqdm progress bar.

    Parameters
    ----------
    func : callable
        Applied to each item.
    items : iterable
        The inputs.
    executor : concurrent.futures.Executor, optional
        Where to run the calls; serially in this process if None.
    progress : bool
        Show a progress bar (one tick per finished item).
    desc : str, optional
        Label of the progress bar.

    Returns
    -------
    list
        The results, in the order of ``items``. The first exception raised by a call is re-raised
        (pending calls are cancelled).
    """
    items = list(items)
    with tqdm(total=len(items), desc=desc, disable=not progress) as bar:
        if executor is None:
            serial = []
            for item in items:
                serial.append(func(item))
                bar.update()
            return serial
        futures = {executor.submit(func, item): k for k, item in enumerate(items)}
        results: list = [None] * len(items)
        try:
            for future in as_completed(futures):
                results[futures[future]] = future.result()
                bar.update()
        except BaseException:
            for future in futures:
                future.cancel()
            raise
        return results
