"""Isolation bands of a frequency response: where the chain's band gap holds the output
below a threshold, with no natural frequency inside.

A response dips below any threshold between neighbouring resonances; only the dips that
overlap a band gap of the chain (the large-payload lattice's gaps, :func:`pendula.band_gaps`,
and the finite chain's own gaps, :func:`pendula.finite_gaps`) and hold no natural frequency
(Sturm counts, :func:`pendula.sturm_count`) are isolation in the paper's sense. A gap that
holds a truncation mode (case III with an even number of links) is split by it into two
bands of kind ``"truncation-split"``; the others are ``"bragg"``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..core.errors import ParameterError
from ..core.units import from_rad_s, to_rad_s

if TYPE_CHECKING:  # pragma: no cover
    from collections.abc import Iterator

    from ..model.chain import Chain

__all__ = ["IsolationBand", "isolation_bands", "below_threshold"]

KINDS = ("gap", "all")


@dataclass(frozen=True)
class IsolationBand:
    """One isolation band; unpacks as ``(low, high)``.

    Attributes
    ----------
    low, high : float
        Edges in ``unit`` (interpolated where the level crosses the threshold).
    unit : str
        The response's frequency unit.
    worst_db : float
        The highest level in the band (the least isolation), dB.
    kind : str
        ``"bragg"`` (a gap with no mode inside), ``"truncation-split"`` (part of a gap split
        by a truncation mode) or ``"dip"`` (``kind="all"``: any interval below the
        threshold that is neither).
    mass : int
        The mass number (1 = top) whose response it is.
    """

    low: float
    high: float
    unit: str
    worst_db: float
    kind: str
    mass: int

    def __iter__(self) -> Iterator[float]:
        return iter((self.low, self.high))

    def __getitem__(self, i: int) -> float:
        return (self.low, self.high)[i]

    def __len__(self) -> int:
        return 2

    def to_dict(self) -> dict[str, Any]:
        return {
            "low": self.low,
            "high": self.high,
            "unit": self.unit,
            "worst_db": self.worst_db,
            "kind": self.kind,
            "mass": self.mass,
        }


def below_threshold(
    f: NDArray[np.float64], col: NDArray[np.float64], threshold_db: float
) -> list[tuple[float, float, int, int]]:
    """Intervals ``(low, high, i, j)`` where ``col`` (dB) is below ``threshold_db``; edges
    interpolated linearly in dB, ``i..j`` the sample indices inside."""
    below = col < threshold_db
    out: list[tuple[float, float, int, int]] = []
    i = 0

    def edge(a: int, b: int) -> float:
        ya, yb = col[a] - threshold_db, col[b] - threshold_db
        if not (np.isfinite(ya) and np.isfinite(yb)) or ya == yb:
            return float(f[b])
        return float(f[a] + (f[b] - f[a]) * ya / (ya - yb))

    while i < f.size:
        if not below[i]:
            i += 1
            continue
        j = i
        while j + 1 < f.size and below[j + 1]:
            j += 1
        lo = edge(i - 1, i) if i > 0 else float(f[0])
        hi = edge(j, j + 1) if j + 1 < f.size else float(f[-1])
        out.append((lo, hi, i, j))
        i = j + 1
    return out


def _gaps(chain: Chain) -> list[tuple[float, float, bool]]:
    """``(low, high, split)`` in rad/s: the finite chain's gaps (or the lattice's where the
    finite chain has none there), ``split`` when a truncation mode lies inside."""
    from ..lattice.bands import MAX_CELL
    from ..lattice.equivalent import detect_period
    from ..lattice.maps import finite_gaps

    if chain.payload <= 0 or detect_period(chain.masses, chain.lengths) > MAX_CELL:
        return []
    fg = finite_gaps(chain)
    out = []
    for (plo, phi), (elo, ehi), inside in zip(fg.predicted, fg.edges, fg.inside, strict=True):
        if np.isfinite(elo) and np.isfinite(ehi) and ehi > elo:
            out.append((float(elo), float(ehi), inside.size > 0))
        else:
            out.append((float(plo), float(phi), False))
    return out


def _modes_between(chain: Chain, wlo: float, whi: float) -> NDArray[np.float64]:
    """Natural frequencies (rad/s) in ``(wlo, whi)``, by Sturm counts and bisection."""
    from ..spectrum.eigvals import eigenvalues_by_index
    from ..spectrum.sturm import sturm_count

    k0, k1 = sturm_count(chain, wlo), sturm_count(chain, whi)
    if k1 <= k0:
        return np.zeros(0)
    if chain.is_rigid:
        from ..spectrum._rigid import rigid_eigenvalues

        w2 = rigid_eigenvalues(chain, index_range=(k0, k1))[0]
    else:
        D, dl2 = chain.linear().ldl_factors
        w2 = eigenvalues_by_index(D, dl2, np.arange(k0, k1), ldl=True)
    w = np.sqrt(np.clip(np.asarray(w2, dtype=float), 0.0, None))
    return w[(w > wlo) & (w < whi)]


def isolation_bands(
    chain: Chain | None,
    frequencies: NDArray[np.float64],
    unit: str,
    omega0: float,
    level_db: NDArray[np.float64],
    threshold_db: float,
    mass: int,
    kind: str = "gap",
) -> list[IsolationBand]:
    """The bands of one response column (see :meth:`pendula.FrequencyResponse.isolation_bands`)."""
    if kind not in KINDS:
        raise ParameterError("kind", "'gap' (bands in a band gap, no mode inside) or 'all'", kind)
    found = below_threshold(frequencies, level_db, threshold_db)
    if kind == "all" or chain is None:
        if kind == "gap":
            raise ParameterError("kind", "'all' for a response that does not know its chain", kind)
        return [
            IsolationBand(lo, hi, unit, float(np.max(level_db[i : j + 1])), "dip", mass)
            for lo, hi, i, j in found
        ]
    gaps = _gaps(chain)
    bands = []
    for lo, hi, _, _ in found:
        if not gaps or hi <= lo:
            continue
        wlo, whi = (float(x) for x in to_rad_s(np.array([lo, hi]), unit, omega0))
        if not any(g[0] < whi and wlo < g[1] for g in gaps):
            continue  # no part of it can meet a gap: skip the modes' search
        # split the interval at the natural frequencies that the output does not show
        cuts = np.concatenate(([wlo], _modes_between(chain, wlo, whi), [whi]))
        for a, b in zip(cuts[:-1], cuts[1:], strict=True):
            tol = 1e-12 * b
            hits = [g for g in gaps if g[0] < b - tol and a + tol < g[1]]
            if not hits:
                continue
            flo, fhi = (float(x) for x in from_rad_s(np.array([a, b]), unit, omega0))
            inside = (frequencies >= flo) & (frequencies <= fhi)
            worst = float(np.max(level_db[inside])) if inside.any() else float(threshold_db)
            modes = cuts[1:-1]
            split = any(
                g[2] or bool(np.any((modes > g[0] * (1 + 1e-9)) & (modes < g[1] * (1 - 1e-9))))
                for g in hits
            )
            kind_ = "truncation-split" if split else "bragg"
            bands.append(IsolationBand(flo, fhi, unit, worst, kind_, mass))
    return bands


def gaps_in_unit(chain: Chain, unit: str) -> list[tuple[float, float]]:
    """The gaps used for the filter, in ``unit`` (for plots and reports)."""
    return [
        (float(a), float(b))
        for a, b in (
            from_rad_s(np.array([lo, hi]), unit, chain.omega0) for lo, hi, _ in _gaps(chain)
        )
    ]
