"""The sweep store's chunk log (``pendula-chunks.log``) and its durable writes: the names
of the store's own files, checksums of files, ``fsync``/``syncfs``, the log's parsing,
appending and repair (see :mod:`pendula.sweep.store` for the layout)."""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import secrets
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..core.errors import PendulaError

__all__ = [
    "LOG_NAME",
    "LOCK_NAME",
    "STORE_FORMAT",
    "DEFAULT_CHUNK",
    "SweepStoreError",
    "Log",
    "parse_log",
    "read_log",
    "done_chunks",
    "append_log",
    "repair_log",
]

LOG_NAME = "pendula-chunks.log"
LOCK_NAME = "pendula-sweep.lock"
#: The log header's format (stores with checksums).
STORE_FORMAT = 2
#: Default number of chains per task (and Zarr chunk).
DEFAULT_CHUNK = 512


class SweepStoreError(PendulaError):
    """A store belongs to another sweep, or is not a sweep store."""


def _digest(data: bytes) -> str:
    return hashlib.blake2b(data, digest_size=16).hexdigest()


def _file_sum(path: Path) -> list[Any] | None:
    """``[size, blake2b-128]`` of a file's bytes, None when there is no file."""
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return None
    return [len(data), _digest(data)]


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _sync_tree(root: Path, files: list[Path]) -> None:
    """Make ``files`` (and their folder entries) durable: one ``syncfs`` of the store's
    file system on Linux, else an ``fsync`` of every file and folder."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            fd = os.open(root, os.O_RDONLY)
            try:
                if libc.syncfs(fd) == 0:
                    return
            finally:
                os.close(fd)
        except (OSError, AttributeError):  # pragma: no cover - no syncfs: fsync each
            pass
    for f in files:  # pragma: no cover - other systems
        with contextlib.suppress(FileNotFoundError):
            _fsync(f)
    for d in {f.parent for f in files} | {root}:  # pragma: no cover
        with contextlib.suppress(OSError):
            _fsync(d)


@dataclass
class Log:
    """The parsed chunk log: its ``header`` (None for an older store), the last ``entries``
    line of each chunk, ``bad`` lines (number, text) and whether the last line is ``torn``."""

    header: dict[str, Any] | None
    entries: dict[int, dict[str, Any]]
    order: list[dict[str, Any]]
    bad: list[int]
    torn: bool


def parse_log(path: str | Path) -> Log:
    p = Path(path) / LOG_NAME
    try:
        text = p.read_bytes().decode("utf-8", errors="replace")
    except FileNotFoundError:
        return Log(None, {}, [], [], False)
    lines = text.split("\n")
    torn = lines[-1] != ""
    header = None
    entries: dict[int, dict[str, Any]] = {}
    order: list[dict[str, Any]] = []
    bad: list[int] = []
    for no, line in enumerate(lines[:-1], start=1):
        try:
            e = json.loads(line)
        except ValueError:
            bad.append(no)
            continue
        if no == 1 and isinstance(e, dict) and "pendula_store" in e:
            header = e
        elif isinstance(e, dict) and isinstance(e.get("chunk"), int) and e["chunk"] >= 0:
            entries[e["chunk"]] = e
            order.append(e)
        else:
            bad.append(no)
    return Log(header, entries, order, bad, torn)


def read_log(path: str | Path) -> list[dict[str, Any]]:
    """The chunk log's chunk entries (``chunk``, ``run``, ``pid``, ``time``, ``files``), in
    order; the header, bad lines and a torn last line (no newline) are left out."""
    return parse_log(path).order


def done_chunks(path: str | Path) -> set[int]:
    return set(parse_log(path).entries)


def append_log(path: str | Path, lines: list[dict[str, Any]]) -> None:
    """Append chunk records: one ``write`` of whole lines, then ``fsync``."""
    data = "".join(json.dumps(e, sort_keys=True) + "\n" for e in lines).encode()
    fd = os.open(Path(path) / LOG_NAME, os.O_WRONLY | os.O_APPEND)
    try:
        os.write(fd, data)
        os.fsync(fd)
    finally:
        os.close(fd)


def repair_log(path: str | Path) -> None:
    """Cut a torn last line (a driver killed while appending) so that the next line starts
    on its own, and drop garbled lines (the chunks they recorded are then computed again);
    called by the driver holding the lock. A rewritten log replaces the old one whole."""
    root = Path(path)
    p = root / LOG_NAME
    data = p.read_bytes()
    if data and not data.endswith(b"\n"):
        keep = data.rfind(b"\n") + 1
        with open(p, "r+b") as f:
            f.truncate(keep)
            f.flush()
            os.fsync(f.fileno())
        data = data[:keep]
    log = parse_log(root)
    if not log.bad:
        return
    lines = data.split(b"\n")[:-1]
    bad = set(log.bad)
    keep_lines = [ln for no, ln in enumerate(lines, start=1) if no not in bad]
    tmp = root / f".{LOG_NAME}.{os.getpid()}.{secrets.token_hex(4)}"
    with open(tmp, "wb") as f:
        f.write(b"".join(ln + b"\n" for ln in keep_lines))
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, p)
    _fsync(root)
