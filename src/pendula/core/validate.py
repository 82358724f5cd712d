"""Input checks shared by the public API (internal).

Numbers are taken strictly: ``bool`` is not a number, text such as ``"1.0"`` is not a
number, complex values are not real numbers. Every refusal is a
:class:`~pendula.core.errors.ParameterError` naming the parameter (and the entry of an
array) and the allowed range.

>>> positive_scalar("mass", 2)
2.0
>>> positive_scalar("mass", "2")
Traceback (most recent call last):
...
pendula.core.errors.ParameterError: mass must be a finite number > 0 (got '2')
"""

from __future__ import annotations

import numbers
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import ParameterError

__all__ = [
    "positive_array",
    "positive_scalar",
    "nonnegative_scalar",
    "finite_scalar",
    "real_scalar",
    "positive_int",
    "seed",
    "pair",
    "frequencies",
    "finite_array",
    "decode_text",
    "read_text",
    "numeric_csv",
]


def _not_a_number(value: Any) -> bool:
    """Values pendula never takes as a real number: booleans, text, complex numbers."""
    if isinstance(value, bool | np.bool_ | str | bytes):
        return True
    return isinstance(value, complex | np.complexfloating) or (
        isinstance(value, numbers.Complex) and not isinstance(value, numbers.Real)
    )


def _as_float_array(name: str, value: Any, allowed: str) -> NDArray[np.float64]:
    if _not_a_number(value) or value is None:
        raise ParameterError(name, allowed, value)
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):
        raise ParameterError(name, allowed, value) from None
    kind = raw.dtype.kind
    if isinstance(value, list | tuple) and kind in "iuf":
        # numpy turns [1.0, True] into [1.0, 1.0]: look at the entries themselves
        if any(isinstance(x, bool | np.bool_ | str | bytes) for x in value):
            raise ParameterError(name, allowed, value)
    if kind == "O":
        if any(x is None or _not_a_number(x) for x in raw.ravel()):
            raise ParameterError(name, allowed, value)
    elif kind not in "iuf":  # booleans, text, complex, dates
        raise ParameterError(name, allowed, value)
    try:
        arr = np.asarray(raw, dtype=float)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(name, allowed, value) from None
    return arr


def real_scalar(name: str, value: Any, allowed: str = "a real number") -> float:
    """Return ``value`` as a float; ``bool``, text and complex values are refused."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if value is None or _not_a_number(value) or isinstance(value, np.ndarray):
        raise ParameterError(name, allowed, value)
    try:
        return float(value)
    except (TypeError, ValueError, OverflowError):
        raise ParameterError(name, allowed, value) from None


def positive_array(name: str, value: Any, *, ndim: int = 1) -> NDArray[np.float64]:
    """Return ``value`` as a float array whose entries are all finite and > 0."""
    arr = np.atleast_1d(_as_float_array(name, value, "a number or a sequence of numbers"))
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
    arr = np.atleast_1d(_as_float_array(name, value, "a number or a sequence of numbers"))
    if not np.isfinite(arr).all():
        i = int(np.flatnonzero(~np.isfinite(arr).ravel())[0])
        raise ParameterError(f"{name}[{i}]", "finite", float(arr.ravel()[i]))
    return arr


def finite_scalar(name: str, value: Any) -> float:
    """Return ``value`` as a finite float."""
    v = real_scalar(name, value, "a finite number")
    if not np.isfinite(v):
        raise ParameterError(name, "a finite number", value)
    return v


def positive_scalar(name: str, value: Any) -> float:
    """Return ``value`` as a finite float > 0."""
    v = real_scalar(name, value, "a finite number > 0")
    if not np.isfinite(v) or v <= 0:
        raise ParameterError(name, "a finite number > 0", value)
    return v


def nonnegative_scalar(name: str, value: Any) -> float:
    """Return ``value`` as a finite float >= 0."""
    v = real_scalar(name, value, "a finite number >= 0")
    if not np.isfinite(v) or v < 0:
        raise ParameterError(name, "a finite number >= 0", value)
    return v


def _integer(name: str, value: Any, allowed: str) -> int:
    """``value`` as an int: a NumPy 0-d array is unwrapped, a float with an integer value
    accepted; ``bool``, other floats and text are refused as not ``allowed``."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
        if isinstance(value, float | np.floating) and float(value).is_integer():
            return int(value)
        raise ParameterError(name, allowed, value)
    return int(value)


def positive_int(name: str, value: Any, *, minimum: int = 1) -> int:
    """Return ``value`` as an int >= ``minimum`` (a float with an integer value is accepted;
    ``bool`` and text are not)."""
    value = _integer(name, value, f"an integer >= {minimum}")
    if value < minimum:
        raise ParameterError(name, f"an integer >= {minimum}", value)
    return int(value)


def seed(name: str, value: Any) -> int:
    """Return a random seed: an integer from 0 to 2**63 - 1 (what
    :func:`numpy.random.default_rng` takes; negative, fractional, NaN and text are refused).

    >>> seed("seed", 3)
    3
    """
    allowed = "an integer from 0 to 2**63 - 1"
    value = _integer(name, value, allowed)
    if not 0 <= int(value) < 2**63:
        raise ParameterError(name, allowed, value)
    return int(value)


def pair(
    name: str, value: Any, allowed: str = "a pair (low, high) of numbers"
) -> tuple[float, float]:
    """Return ``value`` as a pair of floats (text, one number, three numbers are refused;
    the range is the caller's to check).

    >>> pair("band", (1, 2))
    (1.0, 2.0)
    """
    if isinstance(value, str | bytes) or not hasattr(value, "__len__") or len(value) != 2:
        raise ParameterError(name, allowed, value)
    try:
        return (real_scalar(name, value[0], allowed), real_scalar(name, value[1], allowed))
    except ParameterError:
        raise ParameterError(name, allowed, value) from None


def frequencies(name: str, value: Any) -> NDArray[np.float64]:
    """Return frequencies as a 1-D float array of finite values >= 0."""
    arr = np.atleast_1d(_as_float_array(name, value, "a sequence of frequencies (numbers)"))
    if arr.ndim != 1 or arr.size == 0:
        raise ParameterError(name, "a non-empty 1-D sequence of frequencies", value)
    bad = ~np.isfinite(arr) | (arr < 0)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"{name}[{i}]", "finite and >= 0", float(arr[i]))
    return arr


# ---------------------------------------------------------------------- text files
#: Largest text input file pendula reads (a chain file or a CSV), bytes.
MAX_TEXT_BYTES = 256 * 1024**2


def decode_text(data: bytes) -> tuple[str | None, str]:
    """``(text, "")`` for UTF-8 text (a leading byte-order mark dropped), else
    ``(None, reason)`` saying where and why it is not text."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        return None, (
            f"byte 0x{data[exc.start]:02x} on line {line} is not UTF-8 "
            "(a binary file, or text saved as Latin-1?)"
        )
    if "\x00" in text:
        line = text.count("\n", 0, text.index("\x00")) + 1
        return None, f"a NUL byte on line {line} (a binary file?)"
    return (text[1:] if text.startswith("\ufeff") else text), ""


def read_text(name: str, path: str | Path, what: str = "file") -> str:
    """The UTF-8 text of ``path`` (a leading byte-order mark is dropped).

    Raises ``ParameterError`` naming ``name`` and the path if the file is missing, is not
    a regular file, is too large, or is not UTF-8 text (binary, Latin-1...).
    """
    p = Path(path)
    if not p.exists():
        raise ParameterError(name, f"an existing {what}", detail=f"no such file: {p}")
    if not p.is_file():
        raise ParameterError(name, f"a regular {what}", detail=f"not a regular file: {p}")
    if p.stat().st_size > MAX_TEXT_BYTES:
        raise ParameterError(
            name, f"a {what} of at most {MAX_TEXT_BYTES // 1024**2} MiB", detail=f"{p} is larger"
        )
    text, problem = decode_text(p.read_bytes())
    if text is None:
        raise ParameterError(name, f"a UTF-8 text {what}", detail=f"{p}: {problem}")
    return text


def _is_float(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def numeric_csv(
    name: str, path: str | Path, *, min_columns: int = 2, min_rows: int = 2
) -> tuple[str | None, NDArray[np.float64]]:
    """Read a CSV file of numbers: ``(header, data)`` with ``data`` of shape (rows, columns).

    A first line in which no cell is a number is a header. Blank lines and lines starting
    with ``#`` are skipped. Every other line must have the same number of comma-separated
    columns, each a finite number: an empty cell, text, ``nan`` or ``inf`` is refused with
    an error naming the file, the line and the column (never silently dropped).

    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "x.csv"
    >>> _ = p.write_text("t,x\\n0,1\\n1,nan\\n")
    >>> try:
    ...     numeric_csv("csv", p)
    ... except ValueError as exc:
    ...     print(str(exc).split(": ")[-1])
    line 3, column 2 is nan
    """
    p = Path(path)
    text = read_text(name, p, "CSV file")
    header: str | None = None
    rows: list[list[float]] = []
    ncol: int | None = None
    allowed = "finite numbers in every cell"
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        cells = [c.strip() for c in line.split(",")]
        if header is None and not rows and not any(_is_float(c) for c in cells):
            header = line  # a first line of no number at all: column names
            continue
        if ncol is None:
            ncol = len(cells)
        elif len(cells) != ncol:
            raise ParameterError(
                name,
                f"rows of {ncol} columns",
                detail=f"{p}: line {lineno} has {len(cells)}",
            )
        row = []
        for j, cell in enumerate(cells, start=1):
            try:
                x = float(cell)
            except ValueError:
                what = "empty" if not cell else f"{cell[:20]!r}, not a number"
                raise ParameterError(
                    name, allowed, detail=f"{p}: line {lineno}, column {j} is {what}"
                ) from None
            if not np.isfinite(x):
                raise ParameterError(
                    name, allowed, detail=f"{p}: line {lineno}, column {j} is {cell}"
                )
            row.append(x)
        rows.append(row)
    if ncol is None or len(rows) < min_rows:
        raise ParameterError(
            name, f"a CSV file of at least {min_rows} rows of numbers", detail=f"got {p}"
        )
    if ncol < min_columns:
        raise ParameterError(
            name, f"a CSV file of at least {min_columns} columns", detail=f"got {p}"
        )
    return header, np.asarray(rows, dtype=float)
