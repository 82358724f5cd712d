"""Helpers shared by the CLI commands (internal): one-line errors, strict number options
and the output-file policy.

Output policy (one place: :func:`check_outputs`, :func:`output_folder`), checked before
any work is done:

* a command writes only the files its options name (``--png``, ``--data``, ``--animate``,
  ``--plot``) or, for ``--out`` folders, the files it lists in its help;
* it never writes over one of its inputs (the chain file, ``--csv``, ``--measured``), not
  even with ``--force``, and never writes two outputs to one file;
* it refuses to replace an existing file unless ``--force`` is given;
* the format of every output is checked (by its suffix) before anything is computed or
  written.
"""

from __future__ import annotations

import json
import math
import os
import sys
from collections.abc import Callable, Iterable, Sequence
from functools import wraps
from pathlib import Path
from typing import Annotated, Any, TypeVar

import numpy as np
import typer

from ..core.errors import ParameterError, PendulaError
from ..core.extras import MissingExtraError

__all__ = [
    "fail",
    "check_scale",
    "handles_errors",
    "load",
    "print_json",
    "console",
    "ForceOpt",
    "number",
    "positive",
    "nonnegative",
    "finite",
    "output_path",
    "check_outputs",
    "output_folder",
    "frequency_option",
]

F = TypeVar("F", bound=Callable[..., Any])

ForceOpt = Annotated[
    bool,
    typer.Option("--force", help="Replace existing output files (inputs are never replaced)."),
]


def console() -> Any:
    from rich.console import Console

    return Console()


def fail(message: str) -> None:
    """Print a one-line error and exit with code 2."""
    line = " ".join(str(message).split())  # one line, whatever the message holds
    print(f"pendula: error: {line}", file=sys.stderr)
    raise typer.Exit(code=2)


def handles_errors(func: F) -> F:
    """Turn pendula's input errors into a one-line message and exit code 2; close the
    figures the command made (it has saved what it writes)."""

    @wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        try:
            return func(*args, **kwargs)
        except (PendulaError, MissingExtraError) as exc:
            fail(str(exc))
        except OSError as exc:
            where = " -> ".join(
                os.fsdecode(f) for f in (exc.filename, exc.filename2) if f is not None
            )
            fail(f"{exc.strerror or exc}: {where}" if where else str(exc.strerror or exc))
        finally:
            if "matplotlib.pyplot" in sys.modules:
                sys.modules["matplotlib.pyplot"].close("all")

    return wrapper  # type: ignore[return-value]


def load(path: Path) -> Any:
    from ..model.io import load_chain

    return load_chain(path)


def print_json(data: Any) -> None:
    """Print ``data`` as standard JSON: numpy numbers as numbers, and infinities and NaNs
    (an undamped resonance, a missing gap) as null, which JSON has instead."""

    def plain(x: Any) -> Any:
        if isinstance(x, dict):
            return {k: plain(v) for k, v in x.items()}
        if isinstance(x, list | tuple):
            return [plain(v) for v in x]
        if hasattr(x, "tolist") and not isinstance(x, str):
            return plain(x.tolist())
        if isinstance(x, float) and not math.isfinite(x):
            return None
        return x

    print(json.dumps(plain(data), indent=2, default=float, allow_nan=False))


# ---------------------------------------------------------------------- numbers
def number(
    name: str,
    value: float | None,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
    high_open: bool = False,
) -> float:
    """Check a number option: finite and within ``[low, high]`` (open ends if asked).

    Click parses ``nan``, ``inf`` and ``1e999`` as floats; this refuses them, naming the
    option.

    >>> number("--zeta", 0.5, low=0, high=1, high_open=True)
    0.5
    """
    lo = "" if low is None else (f"> {low:g}" if low_open else f">= {low:g}")
    hi = "" if high is None else (f"< {high:g}" if high_open else f"<= {high:g}")
    allowed = "a finite number" + (" " + " and ".join(x for x in (lo, hi) if x) if lo or hi else "")
    if value is None or isinstance(value, bool):
        raise ParameterError(name, allowed, value)
    x = float(value)
    if not math.isfinite(x):
        raise ParameterError(name, allowed, value)
    if low is not None and (x < low or (low_open and x == low)):
        raise ParameterError(name, allowed, value)
    if high is not None and (x > high or (high_open and x == high)):
        raise ParameterError(name, allowed, value)
    return x


def positive(name: str, value: float | None) -> float:
    """A finite number > 0."""
    return number(name, value, low=0.0, low_open=True)


def nonnegative(name: str, value: float | None) -> float:
    """A finite number >= 0."""
    return number(name, value, low=0.0)


def finite(name: str, value: float | None) -> float:
    """A finite number."""
    return number(name, value)


# ---------------------------------------------------------------------- files
def _same_file(a: Path, b: Path) -> bool:
    try:
        if a.resolve() == b.resolve():
            return True
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


def _check_suffix(path: Path, name: str, suffixes: Sequence[str]) -> None:
    p = Path(path)
    if p.suffix.lower() not in suffixes:
        raise ParameterError(
            name, f"a file name ending in {', '.join(suffixes)}", detail=f"got {p}"
        )
    if p.suffix.lower() == ".mp4":
        from matplotlib.animation import FFMpegWriter

        if not FFMpegWriter.isAvailable():
            raise ParameterError(
                name, "a .gif file (MP4 needs ffmpeg, which is not installed)", detail=f"got {p}"
            )


def _check_parents(p: Path, name: str) -> None:
    """The nearest existing ancestor of ``p`` must be a folder (it is created below)."""
    for parent in p.absolute().parents:
        if parent.exists():
            if not parent.is_dir():
                raise ParameterError(
                    name, "a path inside a folder", detail=f"{parent} is a file (got {p})"
                )
            return


def output_path(
    path: Path,
    name: str,
    force: bool,
    inputs: Iterable[Path | None] = (),
    suffixes: Sequence[str] | None = None,
) -> Path:
    """Check one output file before any work (see the module's policy)."""
    p = Path(path)
    if suffixes is not None:
        _check_suffix(p, name, suffixes)
    for src in inputs:
        if src is not None and _same_file(p, Path(src)):
            raise ParameterError(
                name, "a file other than the command's inputs", detail=f"{p} is an input"
            )
    if p.is_dir():
        raise ParameterError(name, "a file name, not a folder", detail=f"got {p}")
    _check_parents(p, name)
    if p.exists() and not force:
        raise ParameterError(name, "a new file", detail=f"{p} exists; pass --force to replace it")
    return p


def check_outputs(
    outputs: Sequence[tuple[str, Path | None, Sequence[str]]],
    inputs: Sequence[Path | None] = (),
    force: bool = False,
) -> None:
    """Check every output of a command before any work: ``(option, path, suffixes)``.

    Each must end in one of its suffixes, none may be an input, a folder or an existing
    file (unless ``force``), and no two may be the same file.
    """
    ins = [Path(p) for p in inputs if p is not None]
    seen: list[tuple[str, Path]] = []
    for name, path, suffixes in outputs:
        if path is None:
            continue
        p = output_path(path, name, force, ins, suffixes)
        for other_name, other in seen:
            if _same_file(p, other):
                raise ParameterError(
                    name, f"a file other than {other_name}", detail=f"both name {p}"
                )
        seen.append((name, p))


def output_folder(
    path: Path,
    name: str,
    force: bool,
    files: Iterable[str],
    inputs: Iterable[Path | None] = (),
) -> Path:
    """Check an output folder before any work: it is a folder (or does not exist yet),
    and none of the ``files`` the command writes in it is an input or exists (unless
    ``force``)."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise ParameterError(name, "a folder", detail=f"{p} is a file")
    _check_parents(p, name)
    ins = [Path(x) for x in inputs if x is not None]
    existing = []
    for f in files:
        target = p / f
        for src in ins:
            if _same_file(target, src):
                raise ParameterError(
                    name,
                    "a folder where no input would be replaced",
                    detail=f"{target} is the input {src}",
                )
        if target.exists():
            existing.append(f)
    if existing and not force:
        shown = ", ".join(existing[:3]) + (", ..." if len(existing) > 3 else "")
        raise ParameterError(
            name,
            "a folder without earlier output",
            detail=f"{p} holds {shown}; pass --force to replace them",
        )
    return p


def frequency_option(name: str, value: float, unit: str, omega0: float) -> float:
    """A frequency option in ``unit``: finite, >= 0, and small enough that its square in
    rad/s is a finite float (``--to 1e308`` in Hz is not)."""
    from ..core.units import check_unit, to_rad_s

    x = nonnegative(name, value)
    with np.errstate(over="ignore"):
        w = float(to_rad_s(x, check_unit(unit), omega0))
    if not math.isfinite(w * w):
        raise ParameterError(name, f"a frequency below 1e150 rad/s (in {unit})", value)
    return x


def check_scale(text: str) -> float | str:
    """``--scale``: ``"auto"`` or a number > 0 (1 = true scale), checked before any work."""
    if text.strip().lower() == "auto":
        return "auto"
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise ParameterError("--scale", "'auto' or a number > 0 (1 = true scale)", text)
    return value
