"""Verifying a sweep store by hashing (never recomputing): :func:`check_store` checks every
logged chunk against the size and checksum in its log line, and the metadata and
coordinates against the log's header; older stores (no checksums) are checked for being
decodable."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .store_grid import Blocks, _attrs, _separator
from .store_log import LOG_NAME, Log, SweepStoreError, _file_sum, parse_log

__all__ = ["StoreCheck", "check_store"]

#: The compressors an older store's arrays may name (Zarr's and numcodecs' usual ones).
_CODECS = (None, "blosc", "zstd", "lz4", "zlib", "gzip", "bz2", "lzma")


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
