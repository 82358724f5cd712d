"""The axes of a sweep: grids, Sobol/random samples and seeds from the ``[vary]`` table
(internal to :mod:`pendula.sweep.spec`, which documents the forms)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core.errors import ParameterError
from ..model.chain import MAX_LINKS

__all__ = [
    "Axis",
    "SweepSpecError",
    "parse_axes",
    "check_values",
    "number",
    "VARIABLE",
    "axis_sizes",
    "check_sizes",
    "check_chunks",
    "MAX_AXIS",
    "MAX_CHUNKS",
]

#: Most values along one axis (its coordinate is one array, in memory and in the store).
MAX_AXIS = 10**8
#: Most chunks of one store (files per metric, log lines, tasks).
MAX_CHUNKS = 10**6
#: Most chains one sweep may hold (the store's index is int64; the grid is never formed).
MAX_CHAINS = 10**12
#: The driver's memory per chunk and metric: the chunk log's lines, parsed while a resume
#: verifies them (measured 650 bytes with four metrics), rounded up.
CHUNK_BYTES = 1024
#: Memory per coordinate value: the value, the sampled unit values, the spec hash's copy
#: and the coordinate written to the store.
VALUE_BYTES = 40

#: What each base form lets vary.
VARIABLE = {
    "ratios": ("n", "mu", "kappa", "rho", "mass", "length", "g"),
    "pattern": ("n", "payload", "g"),
    "explicit": ("payload", "g"),
}
_NONNEGATIVE = ("rho", "payload")


class SweepSpecError(ParameterError):
    """A sweep file or specification has a bad key or value; ``name`` is the field."""

    def __init__(self, name: str, allowed: str, got: object = None, source: str = "") -> None:
        super().__init__(name, allowed, got)
        if source:
            self.args = (f"{source}: {self.args[0]}",)


@dataclass(frozen=True)
class Axis:
    """One dimension of the sweep: ``name`` and its coordinate ``values``; a ``sample``
    dimension also carries the sampled parameters (``params``: name -> values)."""

    name: str
    values: NDArray[Any]
    params: dict[str, NDArray[np.float64]] = field(default_factory=dict)

    @property
    def size(self) -> int:
        return int(self.values.size)


def number(field_: str, x: Any, source: str) -> float:
    if isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(x):
        raise SweepSpecError(field_, "a finite number", x, source=source)
    return float(x)


def _grid_entry(key: str, entry: dict[str, Any], source: str) -> NDArray[np.float64]:
    allowed = {"start", "stop", "num", "log"}
    for k in entry:
        if k not in allowed:
            raise SweepSpecError(f"vary.{key}.{k}", "one of start, stop, num, log", source=source)
    for k in ("start", "stop", "num"):
        if k not in entry:
            raise SweepSpecError(f"vary.{key}.{k}", "given (it is required)", source=source)
    a = number(f"vary.{key}.start", entry["start"], source)
    b = number(f"vary.{key}.stop", entry["stop"], source)
    num = entry["num"]
    if isinstance(num, bool) or not isinstance(num, int) or num < 1:
        raise SweepSpecError(f"vary.{key}.num", "an integer >= 1", num, source=source)
    log = entry.get("log", False)
    if not isinstance(log, bool):
        raise SweepSpecError(f"vary.{key}.log", "true or false", log, source=source)
    if log:
        if a <= 0 or b <= 0:
            raise SweepSpecError(
                f"vary.{key}", "start > 0 and stop > 0 with log = true", (a, b), source=source
            )
        return np.geomspace(a, b, num)
    return np.linspace(a, b, num)


def _sample_kind(entry: dict[str, Any]) -> str | None:
    kinds = [k for k in ("sobol", "random") if k in entry]
    return kinds[0] if len(kinds) == 1 else ("both" if kinds else None)


def memory_budget() -> int:
    """Half the memory this machine has available (bytes)."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024 // 2
    except OSError:
        pass
    try:
        import os

        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")) // 2
    except (ValueError, OSError, AttributeError):  # pragma: no cover
        return 4 * 2**30


def _gb(x: float) -> str:
    return f"{x / 2**30:.3g} GiB"


def axis_sizes(vary: dict[str, Any]) -> dict[str, tuple[int, int]]:
    """``axis -> (values, parameters)`` as the ``[vary]`` table asks, before anything is
    built (entries of a bad form are left to the parser); the sampled entries are one
    ``sample`` axis, named by its first entry."""
    out: dict[str, tuple[int, int]] = {}
    sample = None
    for key, e in vary.items():
        n = None
        if isinstance(e, list):
            n = len(e)
        elif isinstance(e, dict):
            kind = _sample_kind(e)
            raw = e.get(kind) if kind in ("sobol", "random") else e.get("num")
            if isinstance(raw, int) and not isinstance(raw, bool):
                n = raw
            if kind in ("sobol", "random"):
                if n is None:
                    continue
                if sample is None:
                    sample = key
                    out[key] = (n, 1)
                else:
                    m, d = out[sample]
                    out[sample] = (max(m, n), d + 1)
                continue
        if n is not None:
            out[key] = (n, 0)
    return out


def check_sizes(vary: dict[str, Any], source: str = "") -> None:
    """Refuse, naming ``vary.<axis>``, a sweep whose axes would not fit: an axis of more
    than :data:`MAX_AXIS` values, more than :data:`MAX_CHAINS` chains, or coordinates
    needing more than half the available memory, before any is built."""
    sizes = axis_sizes(vary)
    if not sizes:
        return
    for key, (n, d) in sizes.items():
        if n > MAX_AXIS:
            what = "samples" if d else "values"
            raise SweepSpecError(f"vary.{key}", f"at most {MAX_AXIS:.0e} {what} (an axis is "
                                 "one array in memory and in the store)", n, source)  # fmt: skip
    big = max(sizes, key=lambda k: sizes[k][0])
    chains = math.prod(n for n, _ in sizes.values())
    if chains > MAX_CHAINS:
        raise SweepSpecError(f"vary.{big}", f"fewer values: the axes make {chains:.3g} chains, "
                             f"at most {MAX_CHAINS:.0e}", sizes[big][0], source)  # fmt: skip
    need = sum(n * (1 + d) * VALUE_BYTES for n, d in sizes.values())
    budget = memory_budget()
    if need > budget:
        raise SweepSpecError(f"vary.{big}", f"fewer values: the coordinates would need "
                             f"{_gb(need)}, more than half the memory available "
                             f"({_gb(budget)})", sizes[big][0], source)  # fmt: skip


def check_chunks(vary: dict[str, Any], chunk_size: int, metrics: int, source: str = "",
                 chains_bytes: int = 0) -> None:  # fmt: skip
    """Refuse, naming ``vary.<axis>`` (or ``chunk_size``), a sweep of more than
    :data:`MAX_CHUNKS` chunks of ``chunk_size`` chains, or whose chunk bookkeeping (about
    :data:`CHUNK_BYTES` per chunk and metric) or one task's chains (``chains_bytes`` per
    chain) would need more than half the available memory."""
    from .store import Blocks, block_shape

    sizes = axis_sizes(vary)
    if not sizes:
        return
    shape = tuple(n for n, _ in sizes.values())
    blocks = Blocks(shape, block_shape(shape, chunk_size))
    count = math.prod(blocks.grid)
    big = max(sizes, key=lambda k: sizes[k][0])
    budget = memory_budget()
    graph = count * metrics * CHUNK_BYTES
    if count > MAX_CHUNKS or graph > budget:
        per = math.prod(blocks.block)
        raise SweepSpecError(
            f"vary.{big}", f"fewer values, or a larger chunk size: {math.prod(shape):.3g} "
            f"chains in chunks of {per} make {count:.3g} chunks (at most {MAX_CHUNKS:.0e}; "
            f"their bookkeeping would need {_gb(graph)}, half the memory available is "
            f"{_gb(budget)})", sizes[big][0], source,
        )  # fmt: skip
    task = math.prod(blocks.block) * chains_bytes
    if task > budget:
        raise SweepSpecError(
            "chunk_size", f"fewer chains per task: one task's {math.prod(blocks.block)} "
            f"chains would need {_gb(task)}, half the memory available is {_gb(budget)}",
            chunk_size, source,
        )  # fmt: skip


def parse_axes(vary: dict[str, Any], form: str, seed: int, source: str = "") -> tuple[Axis, ...]:
    """The sweep's dimensions from its ``[vary]`` table (see :mod:`pendula.sweep.spec`)."""
    src = source
    check_sizes(vary, src)
    allowed = (*VARIABLE[form], "seed")
    axes: list[Axis] = []
    sampled: dict[str, dict[str, Any]] = {}
    sample_pos = -1
    for key, entry in vary.items():
        if key not in allowed:
            raise SweepSpecError(f"vary.{key}", f"one of {', '.join(allowed)} "
                                 f"(for the {form} form)", source=src)  # fmt: skip
        if isinstance(entry, dict) and _sample_kind(entry) is not None:
            if key in ("n", "seed"):
                raise SweepSpecError(f"vary.{key}", "a list (integers are not sampled)",
                                     entry, src)  # fmt: skip
            if sample_pos < 0:
                sample_pos = len(axes)
            sampled[key] = entry
            continue
        if isinstance(entry, dict):
            values = _grid_entry(key, entry, src)
        elif isinstance(entry, list) and entry:
            values = np.array([_value(key, i, x, src) for i, x in enumerate(entry)])
        else:
            raise SweepSpecError(
                f"vary.{key}", "a non-empty list, {start, stop, num, log} or "
                "{sobol|random = N, low, high}", entry, src,
            )  # fmt: skip
        if key in ("n", "seed"):
            if not np.all(values == np.round(values)):
                raise SweepSpecError(f"vary.{key}", "a list of integers", entry, src)
            values = values.astype(np.int64)
        if len(np.unique(values)) != values.size:
            raise SweepSpecError(f"vary.{key}", "distinct values", entry, src)
        check_values(key, values, src)
        axes.append(Axis(key, values))
    if sampled:
        axes.insert(sample_pos, _samples(sampled, seed, src))
    return tuple(axes)


def _value(key: str, i: int, x: Any, source: str) -> float:
    if key in ("n", "seed"):
        if isinstance(x, bool) or not isinstance(x, int):
            raise SweepSpecError(f"vary.{key}[{i}]", "an integer", x, source)
        return float(x)
    return number(f"vary.{key}[{i}]", x, source)


def check_values(key: str, values: NDArray[Any], source: str = "") -> None:
    """Refuse a value out of range for parameter ``key``."""
    v = np.asarray(values)
    if key == "n":
        bad_at, bad = (v < 1) | (v > MAX_LINKS), f"an integer from 1 to {MAX_LINKS}"
    elif key == "seed":
        bad_at, bad = v < 0, "an integer >= 0"
    elif key in _NONNEGATIVE:
        bad_at, bad = ~(v >= 0), ">= 0"
    else:
        bad_at, bad = ~(v > 0), "> 0"
    where = np.flatnonzero(bad_at)
    if where.size:
        i = int(where[0])
        raise SweepSpecError(f"vary.{key}[{i}]", bad, v[i].item(), source)


def _samples(entries: dict[str, dict[str, Any]], seed: int, src: str) -> Axis:
    kinds = {_sample_kind(e) for e in entries.values()}
    sizes = {e.get("sobol", e.get("random")) for e in entries.values()}
    first = next(iter(entries))
    if kinds == {"both"} or len(kinds) != 1:
        raise SweepSpecError(f"vary.{first}", "sampled the same way as the others "
                             "(all sobol or all random)", source=src)  # fmt: skip
    kind = kinds.pop()
    if len(sizes) != 1:
        raise SweepSpecError(f"vary.{first}.{kind}", "the same N for every sampled entry",
                             sorted(map(str, sizes)), src)  # fmt: skip
    n = sizes.pop()
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise SweepSpecError(f"vary.{first}.{kind}", "an integer >= 1", n, src)
    if kind == "sobol" and n & (n - 1):
        raise SweepSpecError(f"vary.{first}.sobol", "a power of 2 (Sobol balance)", n, src)
    lows, highs, logs = [], [], []
    for key, e in entries.items():
        for k in e:
            if k not in (kind, "low", "high", "log"):
                raise SweepSpecError(f"vary.{key}.{k}", f"one of {kind}, low, high, log",
                                     source=src)  # fmt: skip
        for k in ("low", "high"):
            if k not in e:
                raise SweepSpecError(f"vary.{key}.{k}", "given (it is required)", source=src)
        lo = number(f"vary.{key}.low", e["low"], src)
        hi = number(f"vary.{key}.high", e["high"], src)
        log = e.get("log", False)
        if not isinstance(log, bool):
            raise SweepSpecError(f"vary.{key}.log", "true or false", log, src)
        if not lo < hi or (log and lo <= 0):
            raise SweepSpecError(f"vary.{key}", "low < high (and low > 0 with log)",
                                 (lo, hi), src)  # fmt: skip
        lows.append(lo)
        highs.append(hi)
        logs.append(log)
    d = len(entries)
    if kind == "sobol":
        from scipy.stats import qmc

        rng = np.random.default_rng(seed)
        try:
            sobol = qmc.Sobol(d, scramble=True, rng=rng)
        except TypeError:  # scipy < 1.15 names it seed
            sobol = qmc.Sobol(d, scramble=True, seed=rng)
        u = sobol.random(n)
    else:
        u = np.random.default_rng(seed).random((n, d))
    params = {}
    for j, key in enumerate(entries):
        lo, hi = lows[j], highs[j]
        if logs[j]:
            x = np.exp(np.log(lo) + u[:, j] * (np.log(hi) - np.log(lo)))
        else:
            x = lo + u[:, j] * (hi - lo)
        check_values(key, x, src)
        params[key] = x
    return Axis("sample", np.arange(n, dtype=np.int64), params)
