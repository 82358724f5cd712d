"""The sweep's Zarr store: coordinates, one array per metric, the spec hash, and the chunk log.

Layout (a Zarr v2 group with consolidated metadata, so that ``xarray.open_zarr(STORE)``
opens it as it is):

* one coordinate per dimension (the ``[vary]`` axes; ``sample`` with the sampled parameters
  as coordinates along it);
* one float64 array per metric, ``units`` and ``long_name`` in its attributes, chunked in
  blocks of the task size; never-computed chunks read as NaN;
* the attributes ``pendula_sweep_hash`` (:attr:`SweepSpec.hash`), ``pendula_sweep_spec``
  (the spec as JSON), ``pendula_sweep_chunks`` (chunk shape) and the pendula version;
* ``pendula-chunks.log``: its first line (the header, written with the store) records the
  grid, the arrays and the size and BLAKE2b-128 checksum of every file the store is made
  with (metadata and coordinates); then one line per chunk written, with the size and
  checksum of that chunk's file in every metric's array (``null``: no file, the chunk is
  all NaN, which Zarr does not store). A chunk's line is appended only *after* its files
  are on disk (written, then the file system synced), and the log is synced after each
  append: a chunk is done when, and only when, its line is there, and a power loss cannot
  log a chunk that is not on disk. The last line for a chunk counts.
* ``pendula-sweep.lock`` while a driver writes: its pid, host and start time (one driver per
  store; a lock whose process is gone on this host is stale and taken over).

:func:`check_store` verifies a store by hashing (never recomputing): every logged chunk
against its line, every metadata and coordinate file against the header. Stores of older
pendula (no header, lines without checksums) still open; their chunks can only be checked
for being decodable (``unverified`` in the report).

The store itself is created in a temporary folder beside the target and renamed into place,
so a killed run leaves either no store or a whole empty one.

This module creates, opens, removes (:func:`remove_store`: only the store's own entries)
and writes stores; the concepts it builds on have their own modules, re-exported here:
:mod:`.store_log` (the chunk log, checksums and durable writes), :mod:`.store_grid` (the
chunk grid and the store's files), :mod:`.store_check` (verification) and
:mod:`.store_lock` (one driver per store).
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import secrets
import shutil
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..core.atomic import renamed_error
from .store_check import StoreCheck, check_store
from .store_grid import Blocks, _attrs, _separator, _store_files, block_shape
from .store_lock import Lock, StoreInUseError, check_not_locked, read_lock
from .store_lock import _start_time as _start_time
from .store_log import (
    DEFAULT_CHUNK,
    LOCK_NAME,
    LOG_NAME,
    STORE_FORMAT,
    SweepStoreError,
    _file_sum,
    _fsync,
    _sync_tree,
    append_log,
    done_chunks,
    parse_log,
    read_log,
    repair_log,
)

if TYPE_CHECKING:  # pragma: no cover
    from .spec import SweepSpec

__all__ = [
    "SweepStoreError",
    "block_shape",
    "Blocks",
    "create_store",
    "open_store",
    "read_log",
    "append_log",
    "write_block",
    "LOG_NAME",
    "LOCK_NAME",
    "DEFAULT_CHUNK",
    "check_store",
    "StoreCheck",
    "StoreInUseError",
    "Lock",
    "read_lock",
    "check_not_locked",
    "done_chunks",
    "repair_log",
    "parse_log",
    "is_store",
    "foreign_entries",
    "remove_store",
    "Writer",
]


def _dataset(spec: SweepSpec, block: tuple[int, ...]) -> Any:
    import dask.array as da
    import xarray as xr

    from .. import __version__
    from .metrics import get_metric

    coords: dict[str, Any] = {}
    for a in spec.axes:
        coords[a.name] = (a.name, a.values)
        for k, v in a.params.items():
            coords[k] = (a.name, np.asarray(v, dtype=float))
    unit = spec.metrics["unit"]
    data = {}
    for name in spec.metric_names:
        m = get_metric(name)
        var_attrs = {"units": m.unit_in(unit), "long_name": m.description or name}
        # one lazy Dask chunk (never computed), the Zarr chunks from the encoding: the
        # store's creation costs no task per chunk
        arr = da.full(spec.shape, np.nan, chunks=spec.shape, dtype=float)
        data[name] = (spec.dims, arr, var_attrs)
    attrs: dict[str, Any] = {
        "pendula_sweep_hash": spec.hash,
        "pendula_sweep_spec": json.dumps(spec.to_dict(), sort_keys=True),
        "pendula_sweep_chunks": list(block),
        "pendula_version": __version__,
        "title": spec.name or "pendula sweep",
    }
    if spec.metrics["band"] is not None:
        attrs["band"] = list(spec.metrics["band"])
    attrs["frequency_unit"] = unit
    return xr.Dataset(data, coords=coords, attrs=attrs)


def create_store(path: str | Path, spec: SweepSpec, chunk_size: int,
                 lock: Lock | None = None) -> Blocks:  # fmt: skip
    """A new, empty store for ``spec`` at ``path`` (which must not exist), created whole,
    with its log's header (and ``lock`` taken in it before it appears, if given)."""
    target = Path(path)
    block = block_shape(spec.shape, chunk_size)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.parent / f".{target.name}.{os.getpid()}.{secrets.token_hex(4)}.part"
    try:
        ds = _dataset(spec, block)
        encoding = {name: {"chunks": block} for name in spec.metric_names}
        ds.to_zarr(tmp, compute=False, consolidated=True, zarr_format=2, encoding=encoding)
        header = {
            "pendula_store": STORE_FORMAT,
            "hash": spec.hash,
            "dims": list(spec.dims),
            "shape": list(spec.shape),
            "block": list(block),
            "arrays": list(spec.metric_names),
            "separator": _separator(tmp, spec.metric_names[0]),
            "files": {rel: _file_sum(tmp / rel) for rel in _store_files(tmp)},
        }
        written = [*_store_files(tmp), LOG_NAME]
        (tmp / LOG_NAME).write_text(json.dumps(header, sort_keys=True) + "\n")
        if lock is not None:
            lock.write_into(tmp)
        _sync_tree(tmp, [tmp / rel for rel in written])
        try:
            os.rename(tmp, target)
        except OSError:
            if target.exists():  # another driver made it first
                raise StoreInUseError(
                    f"{target} was created by another driver meanwhile; run again to use it"
                ) from None
            raise
    except BaseException as exc:  # named by the user's path, not the temporary one
        shutil.rmtree(tmp, ignore_errors=True)
        new = renamed_error(exc, tmp, target)
        if new is exc:
            raise
        raise new.with_traceback(exc.__traceback__) from None
    with contextlib.suppress(OSError):
        _fsync(target.parent)
    if lock is not None:
        lock.path = target / LOCK_NAME
    return Blocks(spec.shape, block)


# ---------------------------------------------------------------------- opening, removing
def open_store(path: str | Path, spec: SweepSpec) -> Blocks:
    """The chunk grid of the existing store at ``path``, after checking that it was made
    for ``spec`` (its hash)."""
    p = Path(path)
    log = parse_log(p) if (p / LOG_NAME).is_file() else None
    header = log.header if log is not None else None
    attrs = _attrs(p)
    if header is None and attrs is None:
        if log is not None and (p / ".zattrs").exists():
            raise SweepStoreError(f"{p} is a damaged sweep store (its .zattrs and its "
                                  "log's header are unreadable); use --overwrite to replace "
                                  "it")  # fmt: skip
        raise SweepStoreError(f"{p} exists and is not a pendula sweep store; choose another --out")
    found = header["hash"] if header is not None else attrs["pendula_sweep_hash"]  # type: ignore[index]
    if found != spec.hash:
        raise SweepStoreError(
            f"{p} holds another sweep (spec hash {found[:12]}, this "
            f"spec {spec.hash[:12]}): refusing to add to it; use --out for a new store, or "
            "--overwrite (overwrite=True) to replace it"
        )
    block = header["block"] if header is not None else attrs["pendula_sweep_chunks"]  # type: ignore[index]
    return Blocks(spec.shape, tuple(int(b) for b in block))


def is_store(path: str | Path) -> bool:
    p = Path(path)
    if not (p / LOG_NAME).is_file():
        return False
    return parse_log(p).header is not None or _attrs(p) is not None


_CHUNK_KEY = re.compile(r"^[0-9]+([./][0-9]+)*$")
#: What Zarr leaves of a chunk being written when its writer is killed (the store's own).
_PARTIAL = re.compile(r"^[0-9]+([./][0-9]+)*\.[0-9a-f]{32}\.partial$")


def foreign_entries(path: str | Path) -> list[str]:
    """What in ``path`` is not the store's own (its metadata, arrays, chunk files, log and
    lock): a user's files, which are never removed."""
    p = Path(path)
    log = parse_log(p)
    arrays: set[str] = set()
    if log.header is not None:
        arrays = {rel.split("/", 1)[0] for rel in log.header.get("files", {}) if "/" in rel}
        arrays |= set(log.header.get("arrays", []))
    else:
        with contextlib.suppress(OSError, ValueError):
            meta = json.loads((p / ".zmetadata").read_text())["metadata"]
            arrays = {k.split("/", 1)[0] for k in meta if "/" in k}
    own_top = {".zattrs", ".zgroup", ".zmetadata", LOG_NAME, LOCK_NAME}
    out = []
    for entry in sorted(os.listdir(p)):
        q = p / entry
        if entry in own_top and q.is_file() and not q.is_symlink():
            continue
        if entry.startswith((f".{LOCK_NAME}.", f".{LOG_NAME}.")):  # being written
            continue
        if entry in arrays and q.is_dir() and not q.is_symlink():
            for dirpath, dirs, names in os.walk(q):
                for n in [*names, *dirs]:
                    rel = os.path.relpath(os.path.join(dirpath, n), q).replace(os.sep, "/")
                    full = Path(dirpath) / n
                    if full.is_symlink() or not (
                        (n in (".zarray", ".zattrs") and dirpath == str(q))
                        or _CHUNK_KEY.match(rel) or _PARTIAL.match(rel)
                    ):  # fmt: skip
                        out.append(f"{entry}/{rel}")
            continue
        out.append(entry)
    return out


def remove_store(path: str | Path) -> None:
    """Delete a sweep store: only its own entries, and nothing at all (refused) when it
    holds anything else or is not a sweep store."""
    p = Path(path)
    if not is_store(p):
        raise SweepStoreError(f"{p} is not a pendula sweep store: not removing it")
    foreign = foreign_entries(p)
    if foreign:
        shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3
                                          else "")  # fmt: skip
        raise SweepStoreError(f"{p} holds files that are not the sweep store's own "
                              f"({shown}): not removing it; move them out, or choose another "
                              "--out")  # fmt: skip
    shutil.rmtree(p)


# ---------------------------------------------------------------------- writing
#: Seconds between two commits (sync of the data, then the log's lines) of written chunks.
COMMIT_EVERY = 0.25


class Writer:
    """Writes chunks into an open store (the driver's side): each chunk's data at once;
    its log line after the data are synced (:meth:`commit`, every :data:`COMMIT_EVERY`
    seconds and at the end)."""

    def __init__(self, path: str | Path, blocks: Blocks, names: tuple[str, ...]) -> None:
        import zarr

        self.path = Path(path)
        self.blocks = blocks
        group = zarr.open_group(str(self.path), mode="r+", zarr_format=2)
        self.arrays: dict[str, Any] = {n: group[n] for n in names}
        self.sep = _separator(self.path, names[0])
        self.pending: list[dict[str, Any]] = []
        self.last = time.monotonic()

    def key(self, chunk: int) -> str:
        return self.sep.join(str(int(i)) for i in np.unravel_index(chunk, self.blocks.grid))

    def discard(self, chunks: list[int]) -> None:
        """Remove these chunks' files (damaged ones, before they are computed again: a
        partial chunk is never merged with what a damaged file holds)."""
        for c in chunks:
            for name in self.arrays:
                with contextlib.suppress(FileNotFoundError):
                    (self.path / name / self.key(c)).unlink()

    def write(self, chunk: int, values: dict[str, Any], run: str) -> list[int]:
        """Write the chunk's data; returns the chunks committed now (may be none)."""
        sl = self.blocks.slices(chunk)
        shape = tuple(s.stop - s.start for s in sl)
        key = self.key(chunk)
        sums: dict[str, Any] = {}
        for name, arr in self.arrays.items():
            arr[sl] = np.asarray(values[name], dtype=float).reshape(shape)
            sums[f"{name}/{key}"] = _file_sum(self.path / name / key)
        self.pending.append({"chunk": int(chunk), "run": run, "pid": os.getpid(),
                             "time": time.time(), "files": sums})  # fmt: skip
        if time.monotonic() - self.last >= COMMIT_EVERY:
            return self.commit()
        return []

    def commit(self) -> list[int]:
        """Sync the written chunks' files, then log them (and sync the log)."""
        self.last = time.monotonic()
        if not self.pending:
            return []
        files = [self.path / rel for e in self.pending for rel in e["files"]]
        _sync_tree(self.path, files)
        append_log(self.path, self.pending)
        done = [e["chunk"] for e in self.pending]
        self.pending = []
        return done


def write_block(path: str | Path, blocks: Blocks, chunk: int, values: dict[str, Any],
                run: str) -> None:  # fmt: skip
    """Write one chunk's metrics and record it in the log."""
    w = Writer(path, blocks, tuple(values))
    w.write(chunk, values, run)
    w.commit()
