"""The sweep store's chunk grid (:class:`Blocks`) and what its folder holds: its files,
its attributes, the arrays' chunk-key separator."""

from __future__ import annotations

import itertools
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .store_log import LOCK_NAME, LOG_NAME

__all__ = ["block_shape", "Blocks"]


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


def _store_files(root: Path) -> list[str]:
    """Every file under ``root`` but the log and the lock, relative, sorted."""
    out = []
    for dirpath, _, names in os.walk(root):
        for n in names:
            rel = os.path.relpath(os.path.join(dirpath, n), root).replace(os.sep, "/")
            if rel not in (LOG_NAME, LOCK_NAME):
                out.append(rel)
    return sorted(out)


def _separator(root: Path, array: str) -> str:
    try:
        meta = json.loads((root / array / ".zarray").read_text())
    except (OSError, ValueError):
        return "."
    sep = meta.get("dimension_separator") if isinstance(meta, dict) else None
    return sep if sep in (".", "/") else "."


def _attrs(path: Path) -> dict[str, Any] | None:
    meta = path / ".zattrs"
    if not meta.is_file() or not (path / LOG_NAME).is_file():
        return None
    try:
        data = json.loads(meta.read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and "pendula_sweep_hash" in data else None
