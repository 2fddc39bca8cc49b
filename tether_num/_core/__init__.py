"""Compiled kernels of the numeric layer (numba).

The numpy functions that a kernel calls are marked :func:`compilable` where they are defined: they
stay plain numpy functions (the reference, and the fallback when numba cannot be imported),
written in the subset of Python and numpy that numba compiles. A kernel factory registers them
with numba (:func:`register_compilable`) before compiling, so compiled code can call them by name.
numba is imported only then, never at the import of the package.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

Function = TypeVar("Function", bound=Callable)

_COMPILABLE: list[Callable] = []


def compilable(func: Function) -> Function:
    """Mark ``func`` as callable from compiled kernels; returns it unchanged."""
    _COMPILABLE.append(func)
    return func


def register_compilable() -> None:
    """Register every :func:`compilable` function with numba (needs numba; idempotent)."""
    from numba.extending import register_jitable

    while _COMPILABLE:
        register_jitable(_COMPILABLE.pop())
