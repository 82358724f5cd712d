"""Atomic file writes (internal): write to a temporary file beside the target, then rename.

The temporary file is ``.<name>.<pid>.<random>.part`` in the target's folder. A writer that
is killed (``kill -9``, power loss) leaves it behind; the next write of the same target
removes such stale files (those whose process is gone, or older than a day), so they do not
pile up. Errors raised while writing name the user's path, never the temporary one.
"""

from __future__ import annotations

import contextlib
import os
import secrets
import time
from collections.abc import Callable, Iterator
from pathlib import Path

from .errors import ParameterError

__all__ = [
    "atomic_path",
    "write_text_atomic",
    "write_with",
    "save_figure",
    "figure_formats",
    "figure_format",
    "stale_parts",
    "renamed_error",
]

#: A temporary file older than this (seconds) is stale even if its process id is in use.
STALE_AFTER = 24 * 3600.0


def _part_prefix(target: Path) -> str:
    return f".{target.name}."


def _pid_alive(pid: int) -> bool:
    if pid <= 0:
        return False
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OSError):  # exists but belongs to someone else
        return True
    return True


def stale_parts(path: str | Path) -> list[Path]:
    """The temporary files a killed writer of ``path`` left behind.

    A ``.part`` file of ``path`` is stale when the process that made it no longer runs,
    when its name carries no process id (older pendula), or when it is older than
    :data:`STALE_AFTER`; a live writer's file is never listed.
    """
    target = Path(path)
    prefix = _part_prefix(target)
    out: list[Path] = []
    try:
        entries = list(os.scandir(target.parent))
    except OSError:
        return out
    now = time.time()
    for entry in entries:
        name = entry.name
        if not (name.startswith(prefix) and name.endswith(".part")):
            continue
        middle = name[len(prefix) : -len(".part")]
        head = middle.split(".", 1)[0]
        try:
            old = now - entry.stat(follow_symlinks=False).st_mtime > STALE_AFTER
        except OSError:
            continue
        if old or not head.isdigit() or not _pid_alive(int(head)):
            out.append(Path(entry.path))
    return out


def _clean_stale(target: Path) -> None:
    for p in stale_parts(target):
        with contextlib.suppress(OSError):
            p.unlink()


def _new_part(target: Path) -> Path:
    """Create (exclusively) and return a new temporary file beside ``target``."""
    for _ in range(100):
        tmp = target.parent / f"{_part_prefix(target)}{os.getpid()}.{secrets.token_hex(4)}.part"
        try:
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)  # umask applies
        except FileExistsError:
            continue
        os.close(fd)
        return tmp
    raise FileExistsError(f"could not create a temporary file beside {target}")  # pragma: no cover


def renamed_error(exc: BaseException, tmp: Path, target: Path) -> BaseException:
    """``exc`` with every mention of the temporary ``tmp`` (a file or a folder, and the paths
    inside it) replaced by the user's ``target`` (same type), if possible: in an OSError's
    file names, and in the text of the arguments of any other error (nested in lists and
    tuples too, as a command line in :class:`subprocess.CalledProcessError`)."""
    full, name = str(tmp), tmp.name

    def swap(text: str) -> str:
        return text.replace(full, str(target)).replace(name, target.name)

    def mapped(a: object) -> object:
        if isinstance(a, str):
            return swap(a)
        if isinstance(a, os.PathLike):
            return Path(swap(str(os.fspath(a))))
        if isinstance(a, list | tuple):
            return type(a)(mapped(x) for x in a)
        return a

    if isinstance(exc, OSError):
        names = [None if f is None else os.fsdecode(f) for f in (exc.filename, exc.filename2)]
        if not any(f is not None and (full in f or name in f) for f in names):
            return exc
        f1, f2 = (None if f is None else swap(f) for f in names)
        try:
            if f2 is None:
                return type(exc)(exc.errno, exc.strerror, f1)
            return type(exc)(exc.errno, exc.strerror, f1, None, f2)
        except Exception:  # noqa: BLE001 - an OSError subclass with another signature
            return OSError(exc.errno, exc.strerror, f1)
    args = tuple(mapped(a) for a in exc.args)
    if args == exc.args:
        return exc
    try:
        return type(exc)(*args)
    except Exception:  # noqa: BLE001 - an exception type with another signature
        return exc


_renamed = renamed_error


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it replaces ``path``.

    On any exception the temporary file is removed, ``path`` is left untouched and the
    error names ``path`` (not the temporary file). Stale temporary files of ``path`` left by
    a killed writer are removed first.
    """
    target = Path(path)
    if target.is_dir():
        raise IsADirectoryError(21, "Is a directory", str(target))
    target.parent.mkdir(parents=True, exist_ok=True)
    _clean_stale(target)
    try:
        tmp_path = _new_part(target)
    except OSError as exc:
        raise type(exc)(exc.errno, exc.strerror, str(target)) from None
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            tmp_path.unlink()
        new = _renamed(exc, tmp_path, target)
        if new is exc:
            raise
        raise new.with_traceback(exc.__traceback__) from None


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (UTF-8)."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def write_with(path: str | Path, writer: Callable[[Path], object]) -> Path:
    """Call ``writer(tmp_path)`` and move the result to ``path`` atomically."""
    with atomic_path(path) as tmp:
        writer(tmp)
    return Path(path)


def figure_formats() -> tuple[str, ...]:
    """File formats (suffixes, lower case) matplotlib can write a figure in."""
    from matplotlib.backend_bases import FigureCanvasBase

    return tuple(sorted(FigureCanvasBase.get_supported_filetypes()))


def figure_format(path: str | Path, name: str = "path") -> str:
    """The figure format of ``path`` from its suffix (``png`` without one).

    Raises
    ------
    ParameterError
        If matplotlib cannot write that format.

    >>> figure_format("out.PDF")
    'pdf'
    """
    fmt = Path(path).suffix.lstrip(".").lower() or "png"
    formats = figure_formats()
    if fmt not in formats:
        raise ParameterError(
            name, f"a figure file ending in one of .{', .'.join(formats)}", detail=f"got {path}"
        )
    return fmt


def save_figure(fig: object, path: str | Path, dpi: int = 150) -> Path:
    """Save a matplotlib figure atomically; the format follows the suffix (png, pdf, svg)."""
    target = Path(path)
    fmt = figure_format(target)
    with atomic_path(target) as tmp:
        fig.savefig(tmp, format=fmt, dpi=dpi)  # type: ignore[attr-defined]
    return target
