"""Checks of the arguments of the public functions, one place for all of them.

Each check returns the value in its canonical Python type (``int``, ``float``) or raises a
:class:`~tether_num.errors.ParameterError` that names the argument, repeats the bad value and says
what is allowed. numpy scalars are accepted like Python numbers; booleans are never numbers here.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from .errors import ParameterError


def _short(x: float) -> str:
    """A bound as written by hand: 1e-6, not 1e-06."""
    return f"{x:g}".replace("e-0", "e-").replace("e+0", "e+")


def _closed_ends(closed: bool | tuple[bool, bool]) -> tuple[bool, bool]:
    """Whether the low and the high bound are allowed, from one flag or a pair."""
    return (closed, closed) if isinstance(closed, bool) else closed


def _range_text(
    low: float | None, high: float | None, kind: str, closed: bool | tuple[bool, bool] = True
) -> str:
    low_closed, high_closed = _closed_ends(closed)
    if low is not None and high is not None:
        opening, closing = "[" if low_closed else "(", "]" if high_closed else ")"
        return f"{kind} in {opening}{_short(low)}, {_short(high)}{closing}"
    if low is not None:
        return f"{kind} {'>=' if low_closed else '>'} {_short(low)}"
    if high is not None:
        return f"{kind} {'<=' if high_closed else '<'} {_short(high)}"
    return kind


def check_integer(
    name: str, value: Any, low: int | None = None, high: int | None = None, *, what: str = ""
) -> int:
    """``value`` as an ``int`` if it is an integer (not a bool) in [low, high].

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : object
        The value to check.
    low, high : int, optional
        Inclusive bounds; None for no bound.
    what : str, optional
        What the bounds belong to, for the message ("... out of range for the eigenvalues").

    Returns
    -------
    int
    """
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, np.integer))
        or (low is not None and value < low)
        or (high is not None and value > high)
    ):
        allowed = _range_text(low, high, "integers")
        context = f" for the {what}" if what else ""
        raise ParameterError(
            f"{name} = {_brief(value)} is out of range{context}: allowed {allowed}"
        )
    return int(value)


def check_number(
    name: str,
    value: Any,
    low: float | None = None,
    high: float | None = None,
    *,
    closed: bool | tuple[bool, bool] = True,
) -> float:
    """``value`` as a finite ``float`` (not a bool or a string) in [low, high] (or (low, high)).

    Parameters
    ----------
    name : str
        The argument's name, for the message.
    value : object
        The value to check.
    low, high : float, optional
        Bounds; None for no bound.
    closed : bool or (bool, bool)
        Whether the bounds belong to the allowed range: both, or (low, high) separately.

    Returns
    -------
    float
    """
    number = None
    if not isinstance(value, bool) and isinstance(value, (int, float, np.integer, np.floating)):
        try:
            number = float(value)
        except OverflowError:
            number = None
    low_closed, high_closed = _closed_ends(closed)
    inside = (
        number is not None
        and math.isfinite(number)
        and (low is None or (number >= low if low_closed else number > low))
        and (high is None or (number <= high if high_closed else number < high))
    )
    if number is None or not inside:
        allowed = _range_text(low, high, "finite numbers", closed)
        raise ParameterError(f"{name} = {_brief(value)} is out of range: allowed {allowed}")
    return number


def check_eccentricity(e: Any) -> float:
    """``e`` as a ``float`` if it is the eccentricity of an elliptic orbit, in [0, 1)."""
    return check_number("e", e, 0.0, 1.0, closed=(True, False))


def check_choice(name: str, value: Any, allowed: Sequence[Any]) -> Any:
    """``value`` if it is one of ``allowed`` (compared by equality, booleans excluded)."""
    try:
        known = not isinstance(value, bool) and value in allowed
    except (TypeError, ValueError):  # e.g. an array, whose comparison has no single truth value
        known = False
    if not known:
        raise ParameterError(
            f"{name} = {value!r} is unknown: allowed {', '.join(map(str, allowed))}"
        )
    return value


def check_vector(
    name: str,
    value: Any,
    low: float | None = None,
    high: float | None = None,
    *,
    closed: bool | tuple[bool, bool] = True,
    min_size: int = 1,
    max_size: int | None = None,
    scalar: bool = False,
) -> np.ndarray:
    """``value`` as a one-dimensional float array of finite numbers in [low, high] (or open).

    numpy integer and float elements are accepted like Python numbers; booleans, strings, None,
    nested (2-D or more) and non-finite values are refused. With ``scalar`` a single number is
    accepted too, and returned as a 0-d array.

    Parameters
    ----------
    name : str
        The argument's name, for the message (an element is named ``name[k]``).
    value : object
        The value to check: a sequence or 1-D array of numbers; not a string, and no booleans.
    low, high : float, optional
        Bounds of every element; None for no bound.
    closed : bool or (bool, bool)
        Whether the bounds belong to the allowed range, as for :func:`check_number`.
    min_size, max_size : int, optional
        Allowed number of elements (a bound on the memory and time the caller will spend); None
        for no upper limit.
    scalar : bool
        Whether a single number is allowed (returned with ``ndim`` 0).

    Returns
    -------
    ndarray, float64
        Shape (k,), or () for an allowed single number.
    """
    try:
        array = None if isinstance(value, (str, bytes)) else np.asarray(value)
        if array is not None and array.dtype.kind not in "iuf":
            array = np.asarray(value, dtype=object)  # checked element by element below
    except (TypeError, ValueError):  # ragged nesting
        array = None
    if scalar and array is not None and array.ndim == 0:
        return np.asarray(check_number(name, array[()], low, high, closed=closed))
    if array is None or array.ndim != 1:
        shape = "" if array is None else f" (shape {array.shape})"
        raise ParameterError(
            f"{name} = {_brief(value)}{shape} is not allowed: give "
            f"{'a number or ' if scalar else ''}a one-dimensional sequence of finite numbers"
        )
    if array.size < min_size or (max_size is not None and array.size > max_size):
        allowed = _range_text(min_size, max_size, "sizes")
        raise ParameterError(f"{name} has {array.size} elements: allowed {allowed} at once")
    if array.dtype.kind in "iuf":
        numbers = array.astype(float)
        low_closed, high_closed = _closed_ends(closed)
        bad = ~np.isfinite(numbers)
        if low is not None:
            bad |= numbers < low if low_closed else numbers <= low
        if high is not None:
            bad |= numbers > high if high_closed else numbers >= high
        if not bad.any():
            return numbers
        first = int(np.flatnonzero(bad)[0])
        check_number(f"{name}[{first}]", array[first], low, high, closed=closed)
    return np.array(
        [check_number(f"{name}[{k}]", v, low, high, closed=closed) for k, v in enumerate(array)]
    )


def _brief(value: Any) -> str:
    """repr of ``value`` (a numpy scalar as its Python number), shortened to 60 characters."""
    text = repr(value.item() if isinstance(value, np.generic) else value)
    return text if len(text) <= 60 else text[:57] + "..."


def check_instance(name: str, value: Any, kind: type) -> Any:
    """``value`` if it is an instance of ``kind``."""
    if not isinstance(value, kind):
        raise ParameterError(
            f"{name} = {_brief(value)} is not allowed: give a {kind.__name__} instance"
        )
    return value


def check_array(name: str, value: Any) -> np.ndarray:
    """``value`` as a float64 array of any shape if it holds numbers only (no strings, booleans
    or None); whether they are finite and in range is the caller's check."""
    try:
        array = None if isinstance(value, (str, bytes)) else np.asarray(value)
    except (TypeError, ValueError):  # ragged nesting
        array = None
    if array is None or array.dtype.kind not in "iuf":
        raise ParameterError(
            f"{name} = {_brief(value)} is not allowed: give numbers (an array of floats)"
        )
    return array.astype(float)
