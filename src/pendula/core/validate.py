"""Input checks shared by the public API (internal)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import ParameterError

__all__ = [
    "positive_array",
    "positive_scalar",
    "nonnegative_scalar",
    "positive_int",
    "frequencies",
    "finite_array",
]


def _as_float_array(name: str, value: Any) -> NDArray[np.float64]:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, "a number or a sequence of numbers", value) from None
    return arr


def positive_array(name: str, value: Any, *, ndim: int = 1) -> NDArray[np.float64]:
    """Return ``value`` as a float array whose entries are all finite and > 0."""
    arr = np.atleast_1d(_as_float_array(name, value))
    if arr.ndim != ndim:
        raise ParameterError(name, f"a {ndim}-dimensional sequence", value)
    if arr.size == 0:
        raise ParameterError(name, "a non-empty sequence", value)
    bad = ~np.isfinite(arr) | (arr <= 0)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"{name}[{i}]", "finite and > 0", float(arr[i]))
    return arr


def finite_array(name: str, value: Any) -> NDArray[np.float64]:
    """Return ``value`` as a float array of finite entries."""
    arr = np.atleast_1d(_as_float_array(name, value))
    if not np.isfinite(arr).all():
        i = int(np.flatnonzero(~np.isfinite(arr))[0])
        raise ParameterError(f"{name}[{i}]", "finite", float(arr.ravel()[i]))
    return arr


def positive_scalar(name: str, value: Any) -> float:
    """Return ``value`` as a finite float > 0."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, "a finite number > 0", value) from None
    if not np.isfinite(v) or v <= 0:
        raise ParameterError(name, "a finite number > 0", value)
    return v


def nonnegative_scalar(name: str, value: Any) -> float:
    """Return ``value`` as a finite float >= 0."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, "a finite number >= 0", value) from None
    if not np.isfinite(v) or v < 0:
        raise ParameterError(name, "a finite number >= 0", value)
    return v


def positive_int(name: str, value: Any, *, minimum: int = 1) -> int:
    """Return ``value`` as an int >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise ParameterError(name, f"an integer >= {minimum}", value)
    if value < minimum:
        raise ParameterError(name, f"an integer >= {minimum}", value)
    return int(value)


def frequencies(name: str, value: Any) -> NDArray[np.float64]:
    """Return frequencies as a 1-D float array of finite values >= 0."""
    arr = np.atleast_1d(_as_float_array(name, value))
    if arr.ndim != 1 or arr.size == 0:
        raise ParameterError(name, "a non-empty 1-D sequence of frequencies", value)
    if not np.isfinite(arr).all() or (arr < 0).any():
        raise ParameterError(name, "finite and >= 0", value)
    return arr
