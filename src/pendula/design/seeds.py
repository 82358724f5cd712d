"""The starting points of a design: a coarse grid of two-valued periodic chains within the
bounds, the mode-free interval of a chain around the band, and the projection of an
optimiser's result back into the bounds and totals (and onto catalogues of masses and
lengths)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from .problem import modes_rad_s
from .spec import DesignSpec

__all__ = [
    "n_values",
    "periodic_grid",
    "free_interval",
    "coverage",
    "project",
    "snap",
    "snap_lengths",
    "snap_to",
    "on_catalogues",
    "fit",
    "to_bounds",
]

Arr = NDArray[Any]


def n_values(spec: DesignSpec) -> list[int]:
    lo, hi = spec.links
    if hi - lo < 6:
        return list(range(lo, hi + 1))
    return sorted({int(round(x)) for x in np.linspace(lo, hi, 6)})


def fit(values: Arr, lo: float, hi: float, budget: float | None) -> Arr:
    """Scale a row of (B, n) values down into a budget on their sum, within [lo, hi]."""
    x = np.clip(values, lo, hi)
    if budget is None:
        return x
    for _ in range(4):
        tot = x.sum(axis=-1, keepdims=True)
        x = np.clip(x * np.minimum(1.0, budget / tot), lo, hi)
    return x


def periodic_grid(spec: DesignSpec, n: int, cell: int, k: int = 6) -> tuple[Arr, Arr]:
    """Two-valued periodic chains of ``n`` links (cells of ``cell``), within the bounds."""
    s = spec
    if s.catalogue is not None:
        mv = np.asarray(s.catalogue)
        if mv.size > k:
            mv = mv[np.unique(np.linspace(0, mv.size - 1, k).round().astype(int))]
    else:
        mv = np.geomspace(*s.mass_bounds, k)
    ratios = np.geomspace(0.2, 5.0, 5)
    pos = np.arange(n) % cell == 0  # the first link of each cell carries the first value
    rows_m, rows_l = [], []
    for a in mv:
        for b in mv:
            for kap in ratios:
                for fill in (1.0, 0.7):
                    m = np.where(pos, a, b)
                    ell = np.where(pos, 1.0, kap)
                    ell = ell * fill * s.total_length / ell.sum()
                    rows_m.append(m)
                    rows_l.append(ell)
    M = np.array(rows_m)
    L = np.clip(np.array(rows_l), *s.length_bounds)
    budget = None if s.total_mass is None else s.total_mass - s.payload
    if s.catalogue is None:
        M = fit(M, *s.mass_bounds, budget)
    L = fit(L, *s.length_bounds, s.total_length)
    if s.length_catalogue is not None:
        L = np.array([snap_lengths(s, row) for row in L])
    ok = L.sum(axis=1) <= s.total_length * (1 + 1e-12)
    if budget is not None:
        ok &= M.sum(axis=1) <= budget * (1 + 1e-12)
    M, L = M[ok], L[ok]
    _, keep = np.unique(np.round(np.log(np.hstack((M, L))), 9), axis=0, return_index=True)
    return M[np.sort(keep)], L[np.sort(keep)]


def free_interval(spec: DesignSpec, m: Arr, ell: Arr) -> tuple[float, float]:
    """The mode-free interval (rad/s) around the band's geometric centre."""
    w = modes_rad_s(m, ell, spec.payload, spec.g)
    lo, hi = spec.band_rad_s
    c = np.sqrt(lo * hi)
    below, above = w[w < c], w[w >= c]
    return (float(below[-1]) if below.size else 0.0, float(above[0]) if above.size else np.inf)


def coverage(spec: DesignSpec, a: float, b: float) -> float:
    """Fraction (in log frequency) of the band widened by the margin free of modes."""
    lo, hi = spec.guard_rad_s
    x, y = max(a, lo), min(b, hi)
    return float(np.log(y / x) / np.log(hi / lo)) if y > x else 0.0


def to_bounds(x: Arr, lo: float, hi: float, rel: float = 1e-9) -> Arr:
    """Values within ``rel`` (relative) of a bound are the bound: a buildable value, not
    ``7.999999999999547`` (SLSQP ends within ~1e-10 of an active bound)."""
    x = np.asarray(x, dtype=float)
    return np.where(np.abs(x / lo - 1) <= rel, lo, np.where(np.abs(x / hi - 1) <= rel, hi, x))


def project(spec: DesignSpec, m: Arr, ell: Arr) -> tuple[Arr, Arr]:
    """Clip to the bounds and scale into the totals (SLSQP ends within ~1e-10 of them);
    values within 1e-9 of a bound are the bound (the totals then hold within 1e-9)."""
    m = np.clip(m, *spec.mass_bounds)
    ell = fit(ell[None], *spec.length_bounds, spec.total_length * (1 - 1e-12))[0]
    if spec.total_mass is not None:
        m = fit(m[None], *spec.mass_bounds, (spec.total_mass - spec.payload) * (1 - 1e-12))[0]
    return to_bounds(m, *spec.mass_bounds), to_bounds(ell, *spec.length_bounds)


def snap_to(values: Arr, catalogue: Any, budget: float | None) -> Arr:
    """Each value to the nearest catalogue entry (in log); while the sum is over ``budget``,
    the largest that can steps down the catalogue."""
    cat = np.asarray(catalogue, dtype=float)
    idx = np.argmin(np.abs(np.log(values[:, None] / cat[None])), axis=1)
    if budget is not None:
        for _ in range(idx.size * cat.size + 1):
            if cat[idx].sum() <= budget * (1 + 1e-12):
                break
            free = np.flatnonzero(idx > 0)
            if not free.size:
                break
            idx[free[np.argmax(cat[idx[free]])]] -= 1
    return np.asarray(cat[idx])


def snap(spec: DesignSpec, m: Arr) -> Arr:
    """Each mass to the nearest catalogue mass (in log), lighter ones while the total is over."""
    budget = None if spec.total_mass is None else spec.total_mass - spec.payload
    return snap_to(m, spec.catalogue, budget)


def snap_lengths(spec: DesignSpec, ell: Arr) -> Arr:
    """Each length to the nearest catalogue length (in log), shorter ones while the chain is
    longer than ``total_length``."""
    return snap_to(ell, spec.length_catalogue, spec.total_length)


def on_catalogues(spec: DesignSpec, m: Arr, ell: Arr) -> tuple[Arr, Arr]:
    """The masses and lengths on the spec's catalogues (where it has them)."""
    if spec.catalogue is not None:
        m = snap(spec, m)
    if spec.length_catalogue is not None:
        ell = snap_lengths(spec, ell)
    return m, ell
