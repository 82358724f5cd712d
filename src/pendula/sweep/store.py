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
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import json
import os
import re
import secrets
import shutil
import socket
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..core.atomic import renamed_error
from ..core.errors import PendulaError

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
]

LOG_NAME = "pendula-chunks.log"
LOCK_NAME = "pendula-sweep.lock"
#: The log header's format (stores with checksums).
STORE_FORMAT = 2
#: Default number of chains per task (and Zarr chunk).
DEFAULT_CHUNK = 512


class SweepStoreError(PendulaError):
    """A store belongs to another sweep, or is not a sweep store."""


def block_shape(shape: tuple[int, ...], chunk_size: int) -> tuple[int, ...]:
    """A block of at most ``chunk_size`` chains (at least one): whole trailing axes while
    they fit, then part of the next one.

    >>> block_shape((96, 40, 4), 512)
    (3, 40, 4)
    >>> block_shape((10,), 4)
    (4,)
    """
    out = [1] * len(shape)
    prod = 1
    for ax in range(len(shape) - 1, -1, -1):
        if prod * shape[ax] <= chunk_size:
            out[ax] = shape[ax]
            prod *= shape[ax]
        else:
            out[ax] = max(1, chunk_size // prod)
            break
    return tuple(out)


@dataclass(frozen=True)
class Blocks:
    """The chunk grid: ``block`` shape over ``shape``; chunks numbered in C order."""

    shape: tuple[int, ...]
    block: tuple[int, ...]

    @property
    def grid(self) -> tuple[int, ...]:
        return tuple(-(-s // b) for s, b in zip(self.shape, self.block, strict=True))

    @property
    def count(self) -> int:
        return int(np.prod(self.grid, dtype=np.int64))

    def slices(self, chunk: int) -> tuple[slice, ...]:
        pos = np.unravel_index(chunk, self.grid)
        return tuple(
            slice(int(p) * b, min((int(p) + 1) * b, s))
            for p, b, s in zip(pos, self.block, self.shape, strict=True)
        )

    def points(self, chunk: int) -> list[tuple[int, ...]]:
        """Grid indices of the chunk's chains, in C order."""
        return list(itertools.product(*(range(s.start, s.stop) for s in self.slices(chunk))))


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


def _store_files(root: Path) -> list[str]:
    """Every file under ``root`` but the log and the lock, relative, sorted."""
    out = []
    for dirpath, _, names in os.walk(root):
        for n in names:
            rel = os.path.relpath(os.path.join(dirpath, n), root).replace(os.sep, "/")
            if rel not in (LOG_NAME, LOCK_NAME):
                out.append(rel)
    return sorted(out)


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


def _separator(root: Path, array: str) -> str:
    try:
        meta = json.loads((root / array / ".zarray").read_text())
    except (OSError, ValueError):
        return "."
    sep = meta.get("dimension_separator") if isinstance(meta, dict) else None
    return sep if sep in (".", "/") else "."


# ---------------------------------------------------------------------- the chunk log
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


# ---------------------------------------------------------------------- checking a store
@dataclass
class StoreCheck:
    """What :func:`check_store` found: the chunks ``done`` and verified, ``damaged``
    (chunk -> reason), ``missing`` (never logged), ``unverified`` (logged by an older
    pendula without checksums, decodable), and damaged ``files`` (metadata, coordinates,
    the log's own lines)."""

    path: Path
    dims: tuple[str, ...]
    blocks: Blocks
    done: list[int]
    damaged: dict[int, str]
    missing: list[int]
    unverified: list[int]
    files: dict[str, str]
    legacy: bool
    bad_lines: list[int]

    @property
    def intact(self) -> bool:
        return not self.damaged and not self.files and not self.bad_lines

    @property
    def complete(self) -> bool:
        return self.intact and not self.missing

    def cells(self, chunk: int) -> str:
        sl = self.blocks.slices(chunk)
        parts = []
        for d, s in zip(self.dims, sl, strict=True):
            parts.append(f"{d}[{s.start}]" if s.stop - s.start == 1 else f"{d}[{s.start}:{s.stop}]")
        return ", ".join(parts)

    def _chunks(self, chunks: list[int], reasons: dict[int, str] | None = None) -> str:
        shown = []
        for c in chunks[:3]:
            why = f": {reasons[c]}" if reasons else ""
            shown.append(f"{c} ({self.cells(c)}{why})")
        more = f" and {len(chunks) - 3} more" if len(chunks) > 3 else ""
        return "; ".join(shown) + more

    def summary(self) -> str:
        """One line: intact, incomplete or damaged, naming the chunks and cells."""
        n = self.blocks.count
        if self.files:
            items = list(self.files.items())
            bad = "; ".join(f"{k}: {v}" for k, v in items[:3])
            more = f" and {len(items) - 3} more" if len(items) > 3 else ""
            extra = f"; {len(self.damaged)} chunks damaged too" if self.damaged else ""
            return (f"{self.path} is damaged: {bad}{more}{extra}; the store cannot be "
                    "repaired, run the sweep again with --overwrite")  # fmt: skip
        if self.damaged or self.bad_lines:
            chunks = sorted(self.damaged)
            text = ""
            if chunks:
                text = (f"{len(chunks)} of {n} chunks fail verification: chunk "
                        f"{self._chunks(chunks, self.damaged)}")  # fmt: skip
            if self.bad_lines:
                lines = ", ".join(map(str, self.bad_lines[:5]))
                text += "; " if text else ""
                text += (f"{LOG_NAME} line {lines} torn or garbled (what it recorded counts "
                         f"as missing: {len(self.missing)} of {n} chunks not logged, chunk "
                         f"{self._chunks(self.missing)})")  # fmt: skip
            return (f"{self.path} is damaged: {text}; run the same sweep command again to "
                    "recompute them")  # fmt: skip
        note = (f" ({len(self.unverified)} chunks of an older pendula, without checksums:"
                " decodable, not verified)") if self.unverified else ""  # fmt: skip
        if self.missing:
            return (f"{self.path} is intact but incomplete: "
                    f"{len(self.done) + len(self.unverified)} of {n} chunks "
                    f"done, {len(self.missing)} missing: chunk "
                    f"{self._chunks(self.missing)}; run the sweep command again to "
                    f"compute them{note}")  # fmt: skip
        return f"{self.path} is intact: all {n} chunks verified{note}"


def _header_or_attrs(p: Path, log: Log) -> dict[str, Any]:
    """The grid and arrays from the log's header, else (an older store) from .zattrs."""
    if log.header is not None:
        h = log.header
        return {"dims": tuple(h["dims"]), "shape": tuple(h["shape"]),
                "block": tuple(h["block"]), "arrays": tuple(h["arrays"]),
                "separator": h.get("separator", ".")}  # fmt: skip
    attrs = _attrs(p)
    try:
        if attrs is None:
            raise KeyError(".zattrs")
        # from the files, not the spec: a spec of a metric not registered here still reads
        names = tuple(json.loads(attrs["pendula_sweep_spec"])["metrics"]["names"])
        meta = json.loads((p / names[0] / ".zarray").read_text())
        dims = json.loads((p / names[0] / ".zattrs").read_text())["_ARRAY_DIMENSIONS"]
        return {"dims": tuple(dims), "shape": tuple(int(k) for k in meta["shape"]),
                "block": tuple(int(b) for b in attrs["pendula_sweep_chunks"]),
                "arrays": names, "separator": _separator(p, names[0])}  # fmt: skip
    except (OSError, ValueError, KeyError, TypeError, IndexError):
        raise SweepStoreError(
            f"{p} is damaged: neither its log's header nor its metadata "
            "can be read; run the sweep again with --overwrite"
        ) from None


def _legacy_ok(p: Path, array: str, key: str, items: int) -> str:
    """'' when an older store's chunk file decodes to ``items`` float64 values (or is
    absent: all NaN), else why not."""
    f = p / array / key
    try:
        data = f.read_bytes()
    except FileNotFoundError:
        return ""
    try:
        meta = json.loads((p / array / ".zarray").read_text())
        comp = meta.get("compressor")
        if comp and comp.get("id") == "blosc":
            nbytes, cbytes = (int.from_bytes(data[a:b], "little") for a, b in ((4, 8), (12, 16)))
            if len(data) < 16 or cbytes != len(data) or nbytes != 8 * items:
                return f"{array}/{key} truncated or garbled ({len(data)} bytes)"
        if comp:
            import numcodecs

            raw = numcodecs.get_codec(comp).decode(data)
        else:
            raw = data
        if len(memoryview(raw).cast("B")) != 8 * items:
            return f"{array}/{key} decodes to the wrong size"
    except Exception:  # noqa: BLE001 - any failure to decode is damage
        return f"{array}/{key} does not decode"
    return ""


def check_store(path: str | Path) -> StoreCheck:
    """Verify a store by hashing: every logged chunk's files against its log line, the
    metadata and coordinates against the log's header. Raises :class:`SweepStoreError`
    when ``path`` is not a sweep store at all."""
    p = Path(path)
    if not p.is_dir() or not (p / LOG_NAME).is_file():
        raise SweepStoreError(f"{p} is not a pendula sweep store (no {LOG_NAME})")
    log = parse_log(p)
    if log.header is None and _attrs(p) is None:
        if log.bad and (p / ".zattrs").exists():
            raise SweepStoreError(f"{p} is damaged: its log's header (line 1) and its "
                                  ".zattrs are unreadable; run the sweep again with "
                                  "--overwrite")  # fmt: skip
        raise SweepStoreError(f"{p} is not a pendula sweep store")
    info = _header_or_attrs(p, log)
    blocks = Blocks(info["shape"], info["block"])
    files: dict[str, str] = {}
    if log.header is not None:
        for rel, want in sorted(log.header.get("files", {}).items()):
            got = _file_sum(p / rel)
            if got is None:
                files[rel] = "deleted"
            elif got != want:
                files[rel] = (f"{got[0]} bytes, not {want[0]}" if got[0] != want[0]
                              else "checksum differs")  # fmt: skip
    if 1 in log.bad:
        files[f"{LOG_NAME} line 1 (its header)"] = "torn or garbled"
    if log.header is None:  # an older store: its metadata can only be read, not verified
        for a in info["arrays"]:
            try:
                comp = json.loads((p / a / ".zarray").read_text()).get("compressor")
            except (OSError, ValueError, AttributeError):
                files[f"{a}/.zarray"] = "unreadable"
                continue
            cid = comp.get("id") if isinstance(comp, dict) else comp
            if cid not in _CODECS:
                files[f"{a}/.zarray"] = f"codec {cid!r} is not one a sweep store is made with"
    damaged: dict[int, str] = {}
    done: list[int] = []
    unverified: list[int] = []
    grid = blocks.grid
    for c, e in sorted(log.entries.items()):
        if c >= blocks.count:
            files[f"{LOG_NAME} chunk {c}"] = f"beyond the {blocks.count} chunks"
            continue
        key = info["separator"].join(str(int(i)) for i in np.unravel_index(c, grid))
        sums = e.get("files")
        if not isinstance(sums, dict):
            items = int(np.prod(blocks.block))
            why = next((w for a in info["arrays"] if (w := _legacy_ok(p, a, key, items))), "")
            if why:
                damaged[c] = why
            else:
                unverified.append(c)
            continue
        why = ""
        for a in info["arrays"]:
            rel = f"{a}/{key}"
            if rel not in sums:
                why = f"{rel} not in its log line"
                break
            want, got = sums[rel], _file_sum(p / rel)
            if want == got:
                continue
            if got is None:
                why = f"{rel} deleted"
            elif want is None:
                why = f"{rel} present where the chunk had no file"
            elif got[0] != want[0]:
                why = f"{rel} has {got[0]} bytes, not {want[0]}"
            else:
                why = f"{rel} checksum differs"
            break
        if why:
            damaged[c] = why
        else:
            done.append(c)
    missing = [c for c in range(blocks.count) if c not in log.entries]
    return StoreCheck(p, tuple(info["dims"]), blocks, done, damaged, missing, unverified,
                      files, log.header is None, [n for n in log.bad if n != 1])  # fmt: skip


# ---------------------------------------------------------------------- the lock
def _host() -> str:
    return socket.gethostname()


def _start_time(pid: int) -> str | None:
    """The process's start time (Linux: /proc), to tell a reused pid from its owner."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return stat.rsplit(")", 1)[-1].split()[19]


class StoreInUseError(SweepStoreError):
    """Another driver holds the store's lock."""


class Lock:
    """One driver per store: ``pendula-sweep.lock`` holds the owner's pid, host, process
    start time and run; created whole (a hard link of a complete file), so that a lock is
    never seen half-written. A lock whose process no longer runs on this host is stale."""

    def __init__(self, run: str) -> None:
        self.run = run
        self.path: Path | None = None
        self.info = {"pid": os.getpid(), "host": _host(), "start": _start_time(os.getpid()),
                     "run": run, "time": time.time()}  # fmt: skip

    def write_into(self, folder: Path) -> None:
        target = folder / LOCK_NAME
        tmp = folder / f".{LOCK_NAME}.{os.getpid()}.{secrets.token_hex(4)}"
        tmp.write_text(json.dumps(self.info) + "\n")
        try:
            os.link(tmp, target)
        finally:
            tmp.unlink()
        self.path = target

    def acquire(self, store: Path) -> None:
        """Take the lock of an existing store, or raise :class:`StoreInUseError`."""
        for _ in range(3):
            try:
                self.write_into(store)
                return
            except FileExistsError:
                pass
            owner = read_lock(store)
            if owner is not None and _alive(owner):
                raise StoreInUseError(_in_use(store, owner))
            stale = store / f".{LOCK_NAME}.stale.{os.getpid()}.{secrets.token_hex(4)}"
            with contextlib.suppress(FileNotFoundError):
                os.rename(store / LOCK_NAME, stale)
                stale.unlink()
        raise StoreInUseError(f"{store}: could not take its lock {store / LOCK_NAME}")

    def release(self) -> None:
        if self.path is None:
            return
        owner = read_lock(self.path.parent)
        if owner is not None and owner.get("run") == self.run:
            with contextlib.suppress(FileNotFoundError):
                self.path.unlink()
        self.path = None


def read_lock(store: str | Path) -> dict[str, Any] | None:
    """The lock's owner (``pid``, ``host``, ``start``, ``run``, ``time``), None if unlocked
    (an unreadable lock reads as ``{}``: no live owner can be told)."""
    try:
        text = (Path(store) / LOCK_NAME).read_text()
    except FileNotFoundError:
        return None
    except OSError:
        return {}
    try:
        data = json.loads(text)
    except ValueError:
        return {}
    return data if isinstance(data, dict) else {}


def _alive(owner: dict[str, Any]) -> bool:
    """Whether a lock's owner may still run: another host's is assumed alive."""
    pid = owner.get("pid")
    if not isinstance(pid, int):
        return False
    if owner.get("host") != _host():
        return True
    if pid == os.getpid():
        return owner.get("run") is not None  # this process: another run in it holds it
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        pass
    start = owner.get("start")
    return start is None or _start_time(pid) in (None, start)


def _in_use(store: Path, owner: dict[str, Any]) -> str:
    since = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(float(owner.get("time", 0))))
    return (f"{store} is in use by another driver (pid {owner.get('pid')} on "
            f"{owner.get('host')}, since {since}; lock {store / LOCK_NAME}): refusing a "
            "second one; wait for it, or remove the lock if that driver is gone")  # fmt: skip


def check_not_locked(store: Path) -> None:
    """Raise :class:`StoreInUseError` if a live driver holds ``store``'s lock."""
    owner = read_lock(store)
    if owner is not None and _alive(owner):
        raise StoreInUseError(_in_use(store, owner))


# ---------------------------------------------------------------------- opening, removing
def _attrs(path: Path) -> dict[str, Any] | None:
    meta = path / ".zattrs"
    if not meta.is_file() or not (path / LOG_NAME).is_file():
        return None
    try:
        data = json.loads(meta.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and "pendula_sweep_hash" in data else None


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


#: The compressors an older store's arrays may name (Zarr's and numcodecs' usual ones).
_CODECS = (None, "blosc", "zstd", "lz4", "zlib", "gzip", "bz2", "lzma")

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
