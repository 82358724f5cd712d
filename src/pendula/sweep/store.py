"""The sweep's Zarr store: coordinates, one array per metric, the spec hash, and the chunk log.

Layout (a Zarr v2 group with consolidated metadata, so that ``xarray.open_zarr(STORE)``
opens it as it is):

* one coordinate per dimension (the ``[vary]`` axes; ``sample`` with the sampled parameters
  as coordinates along it);
* one float64 array per metric, ``units`` and ``long_name`` in its attributes, chunked in
  blocks of the task size; never-computed chunks read as NaN;
* the attributes ``pendula_sweep_hash`` (:attr:`SweepSpec.hash`), ``pendula_sweep_spec``
  (the spec as JSON), ``pendula_sweep_chunks`` (chunk shape) and the pendula version;
* ``pendula-chunks.log``: one line per chunk written, appended (one ``write``) only *after*
  every metric's data of that chunk is in the store. A chunk is done when, and only when,
  its line is there: a driver killed while writing a chunk leaves no line, and the chunk is
  computed and written again, whole, by the next run. The log is also the proof that no
  chunk was written twice.

The store itself is created in a temporary folder beside the target and renamed into place,
so a killed run leaves either no store or a whole empty one.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import os
import secrets
import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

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
    "DEFAULT_CHUNK",
]

LOG_NAME = "pendula-chunks.log"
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
        arr = da.full(spec.shape, np.nan, chunks=block, dtype=float)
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


def create_store(path: str | Path, spec: SweepSpec, chunk_size: int) -> Blocks:
    """A new, empty store for ``spec`` at ``path`` (which must not exist), created whole."""
    target = Path(path)
    block = block_shape(spec.shape, chunk_size)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.parent / f".{target.name}.{os.getpid()}.{secrets.token_hex(4)}.part"
    try:
        _dataset(spec, block).to_zarr(tmp, compute=False, consolidated=True, zarr_format=2)
        (tmp / LOG_NAME).touch()
        os.rename(tmp, target)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return Blocks(spec.shape, block)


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
    attrs = _attrs(p)
    if attrs is None:
        raise SweepStoreError(f"{p} exists and is not a pendula sweep store; choose another --out")
    if attrs["pendula_sweep_hash"] != spec.hash:
        raise SweepStoreError(
            f"{p} holds another sweep (spec hash {attrs['pendula_sweep_hash'][:12]}, this "
            f"spec {spec.hash[:12]}): refusing to add to it; use --out for a new store, or "
            "--overwrite (overwrite=True) to replace it"
        )
    return Blocks(spec.shape, tuple(int(b) for b in attrs["pendula_sweep_chunks"]))


def is_store(path: str | Path) -> bool:
    return _attrs(Path(path)) is not None


def remove_store(path: str | Path) -> None:
    """Delete a sweep store (refused for anything else)."""
    p = Path(path)
    if not is_store(p):
        raise SweepStoreError(f"{p} is not a pendula sweep store: not removing it")
    shutil.rmtree(p)


def read_log(path: str | Path) -> list[dict[str, Any]]:
    """The chunk log's entries (``chunk``, ``run``, ``pid``, ``time``), in order; a torn
    last line (no newline) is ignored."""
    p = Path(path) / LOG_NAME
    try:
        text = p.read_text()
    except FileNotFoundError:
        return []
    out = []
    for line in text.split("\n")[:-1]:
        with contextlib.suppress(ValueError):
            entry = json.loads(line)
            if isinstance(entry, dict) and isinstance(entry.get("chunk"), int):
                out.append(entry)
    return out


def done_chunks(path: str | Path) -> set[int]:
    return {e["chunk"] for e in read_log(path)}


def append_log(path: str | Path, chunk: int, run: str) -> None:
    """Record ``chunk`` as done: one line, appended with a single ``write``."""
    line = json.dumps({"chunk": int(chunk), "run": run, "pid": os.getpid(), "time": time.time()})
    fd = os.open(Path(path) / LOG_NAME, os.O_WRONLY | os.O_APPEND)
    try:
        os.write(fd, (line + "\n").encode())
    finally:
        os.close(fd)


class Writer:
    """Writes chunks into an open store (the driver's side)."""

    def __init__(self, path: str | Path, blocks: Blocks, names: tuple[str, ...]) -> None:
        import zarr

        self.path = Path(path)
        self.blocks = blocks
        group = zarr.open_group(str(self.path), mode="r+", zarr_format=2)
        self.arrays: dict[str, Any] = {n: group[n] for n in names}

    def write(self, chunk: int, values: dict[str, Any], run: str) -> None:
        sl = self.blocks.slices(chunk)
        shape = tuple(s.stop - s.start for s in sl)
        for name, arr in self.arrays.items():
            arr[sl] = np.asarray(values[name], dtype=float).reshape(shape)
        append_log(self.path, chunk, run)


def write_block(path: str | Path, blocks: Blocks, chunk: int, values: dict[str, Any],
                run: str) -> None:  # fmt: skip
    """Write one chunk's metrics and record it in the log."""
    Writer(path, blocks, tuple(values)).write(chunk, values, run)
