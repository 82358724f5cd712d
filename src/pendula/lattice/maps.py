"""Band-gap maps against mu, kappa, rho or the number of cells, and the evolution of a finite
chain's poles with the payload ratio (the paper's Figure 5b)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.errors import ParameterError
from ..core.results import Result
from .bands import band_gaps

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["GapMap", "gap_map", "PoleEvolution", "pole_evolution", "FiniteGaps", "finite_gaps"]


@dataclass(frozen=True, repr=False)
class GapMap(Result):
    """Gap edges (rad/s) against a swept parameter; ``lower``/``upper`` have shape
    (len(values), ngaps), NaN where a gap is absent."""

    parameter: str
    values: NDArray[np.float64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    omega0: float
    log: bool = False

    def to_xarray(self) -> Any:
        import xarray as xr

        dims = (self.parameter, "gap")
        return xr.Dataset(
            {
                "lower": (dims, self.lower, {"units": "rad/s"}),
                "upper": (dims, self.upper, {"units": "rad/s"}),
            },
            coords={self.parameter: self.values, "gap": np.arange(self.lower.shape[1])},
            attrs={"omega0": self.omega0},
        )

    def plot(self, ax: Any = None, unit: str = "Omega") -> Any:
        from ..plotting.bands import plot_gap_map

        return plot_gap_map(self, ax=ax, unit=unit)


def gap_map(
    parameter: str,
    values: ArrayLike,
    n: int = 40,
    mu: float = 1.0,
    kappa: float = 1.0,
    rho: float = 1e3,
    mass: float = 1.0,
    length: float = 1.0,
    g: float = 9.81,
) -> GapMap:
    """Gap edges of the paper's chains against ``"mu"`` or ``"kappa"`` (large-payload
    lattice), or against ``"rho"`` and ``"cells"`` (finite chain of ``n`` links: edges from
    its poles around the lattice's gaps).

    Edges are in rad/s with ``omega0`` of the first link (which does not depend on mu or
    kappa), so the Omega view is the paper's.

    >>> gm = gap_map("mu", [0.25, 0.5])
    >>> [round(float(x), 4) for x in gm.upper[:, 0] / gm.omega0]   # sqrt(2 / mu)
    [2.8284, 2.0]
    """
    from ..model.chain import Chain

    vals = np.atleast_1d(np.asarray(values, dtype=float))
    if parameter not in ("mu", "kappa", "rho", "cells"):
        raise ParameterError("parameter", "one of 'mu', 'kappa', 'rho', 'cells'", parameter)
    lows: list[list[float]] = []
    highs: list[list[float]] = []
    omega0 = Chain.from_ratios(2, mu=mu, kappa=kappa, rho=rho, mass=mass, length=length, g=g).omega0
    for val in vals:
        kw = {"mu": mu, "kappa": kappa, "rho": rho}
        nn = n
        if parameter == "cells":
            nn = int(val) * 2
        else:
            kw[parameter] = float(val)
        chain = Chain.from_ratios(nn, mass=mass, length=length, g=g, **kw)
        s = omega0 / chain.omega0
        if parameter in ("mu", "kappa"):
            gaps = [(lo * s, hi * s) for lo, hi in band_gaps(chain)]
        else:
            fg = finite_gaps(chain)
            gaps = [(lo * s, hi * s) for lo, hi in fg.edges]
        lows.append([g_[0] for g_ in gaps])
        highs.append([g_[1] for g_ in gaps])
    width = max((len(r) for r in lows), default=0)
    lo_arr = np.full((vals.size, width), np.nan)
    hi_arr = np.full((vals.size, width), np.nan)
    for i, (lo, hi) in enumerate(zip(lows, highs, strict=True)):
        lo_arr[i, : len(lo)] = lo
        hi_arr[i, : len(hi)] = hi
    return GapMap(parameter, vals, lo_arr, hi_arr, omega0, log=parameter == "rho")


@dataclass(frozen=True, repr=False)
class FiniteGaps(Result):
    """Gaps of a finite chain found from Sturm counts around its lattice's gaps.

    ``edges[j]`` is (highest pole below, lowest pole above) lattice gap ``j`` in rad/s,
    ``inside[j]`` the poles (rad/s) that lie inside it (truncation modes)."""

    predicted: tuple[tuple[float, float], ...]
    edges: tuple[tuple[float, float], ...]
    inside: tuple[NDArray[np.float64], ...]
    omega0: float

    def __repr__(self) -> str:
        """The gaps in rad/s, Hz and Omega, one per line.

        >>> from pendula import Chain
        >>> print(finite_gaps(Chain.from_ratios(15, mu=0.25, rho=1e3)))  # doctest: +ELLIPSIS
        FiniteGaps(1 gap, omega0 = 99.05 rad/s)
          gap 1: ... rad/s, ... Hz, Omega 1.409 - 2.838 (lattice 1.414 - 2.828)
        """
        w0 = self.omega0
        lines = [
            f"FiniteGaps({len(self.edges)} gap{'s' * (len(self.edges) != 1)}, "
            f"omega0 = {w0:.4g} rad/s)"
        ]
        for j, ((lo, hi), (plo, phi)) in enumerate(zip(self.edges, self.predicted, strict=True)):
            tpi = 2 * np.pi
            line = (
                f"  gap {j + 1}: {lo:.4g} - {hi:.4g} rad/s, {lo / tpi:.4g} - {hi / tpi:.4g} Hz, "
                f"Omega {lo / w0:.4g} - {hi / w0:.4g} (lattice {plo / w0:.4g} - {phi / w0:.4g})"
            )
            if self.inside[j].size:
                line += "; in-gap modes, Omega: " + ", ".join(
                    f"{x / w0:.4g}" for x in self.inside[j]
                )
            lines.append(line)
        return "\n".join(lines)

    __str__ = __repr__

    @property
    def truncation_modes(self) -> NDArray[np.float64]:
        """All in-gap poles, rad/s."""
        return np.concatenate(self.inside) if self.inside else np.zeros(0)

    def to_xarray(self) -> Any:
        import xarray as xr

        e = np.asarray(self.edges, dtype=float).reshape(-1, 2)
        p = np.asarray(self.predicted, dtype=float).reshape(-1, 2)
        return xr.Dataset(
            {
                "lower": ("gap", e[:, 0], {"units": "rad/s"}),
                "upper": ("gap", e[:, 1], {"units": "rad/s"}),
                "predicted_lower": ("gap", p[:, 0], {"units": "rad/s"}),
                "predicted_upper": ("gap", p[:, 1], {"units": "rad/s"}),
                "n_inside": ("gap", np.array([x.size for x in self.inside], dtype=int)),
            },
            attrs={"omega0": self.omega0},
        )


#: Above this many links the band spacing near a gap edge (~1/n^2) is below what Sturm
#: counts resolve, so the edges are the poles next to the lattice's gap, found by
#: bracketed bisection.
LARGE_CHAIN = 20_000


def _large_chain_edges(
    D: NDArray[np.float64], dl2: NDArray[np.float64], lo2: float, hi2: float
) -> tuple[tuple[float, float], NDArray[np.float64]]:
    """Edges (rad/s) and in-gap poles of the widest pole-free interval near a predicted gap
    ``(lo2, hi2)`` (in omega^2), from Sturm counts on a grid refined by bisection; ``(D, dl2)``
    is the string's factored form, :attr:`pendula.LinearModel.ldl_factors`."""
    from ..spectrum.eigvals import eigenvalues_by_index, sturm_counts

    grid = np.linspace(0.7 * lo2, 1.3 * hi2, 64)
    counts = sturm_counts(D, dl2, grid, ldl=True)
    flat = np.diff(counts) == 0
    # runs of flat intervals; a jump of one or two poles between two flat runs of at least
    # two intervals each is a truncation mode inside the gap
    runs: list[list[int]] = []
    i = 0
    while i < flat.size:
        if flat[i]:
            j = i
            while j + 1 < flat.size and flat[j + 1]:
                j += 1
            runs.append([i, j])
            i = j + 1
        else:
            i += 1
    if not runs:
        return (np.nan, np.nan), np.zeros(0)
    merged = [runs[0]]
    for r in runs[1:]:
        prev = merged[-1]
        jump = int(counts[r[0]] - counts[prev[1] + 1])
        if r[0] - prev[1] == 2 and 0 < jump <= 2 and min(prev[1] - prev[0], r[1] - r[0]) >= 1:
            prev[1] = r[1]
        else:
            merged.append(r)
    best = max(merged, key=lambda r: grid[r[1] + 1] - grid[r[0]])
    i0, i1 = best[0], best[1] + 1
    k_lo, k_hi = int(counts[i0]), int(counts[i1])
    n = D.size
    idx = np.array([max(k_lo - 1, 0), min(k_hi, n - 1)])
    lo_b = np.array([grid[max(i0 - 1, 0)] if i0 > 0 else 0.0, grid[i1]])
    hi_b = np.array([grid[i0], grid[min(i1 + 1, grid.size - 1)]])
    w2 = eigenvalues_by_index(D, dl2, idx, brackets=(lo_b, hi_b), rtol=1e-12, ldl=True)
    inner = np.arange(k_lo, k_hi)
    w_in = eigenvalues_by_index(D, dl2, inner, rtol=1e-12, ldl=True) if inner.size else np.zeros(0)
    w = np.sqrt(np.clip(w2, 0, None))
    return (float(w[0]), float(w[1])), np.sqrt(np.clip(w_in, 0, None))


def finite_gaps(chain: Chain) -> FiniteGaps:
    """Gaps of the finite chain itself, in O(n) per probe, around its lattice's gaps.

    Sturm counts bracket each gap of the large-payload lattice; the few poles around it come
    from bisection on Sturm counts (no eigensolve). A pole both of whose neighbours are
    more than four typical band spacings away is a truncation (in-gap) mode; the gap is
    then the widest spacing left. Works for chains too long to diagonalise.

    >>> from pendula import Chain
    >>> fg = finite_gaps(Chain.from_ratios(14, kappa=0.2, rho=1e8))
    >>> [round(float(x / fg.omega0), 4) for x in fg.truncation_modes]   # sqrt(1 + 1/kappa)
    [2.4495]
    """
    from ..spectrum.eigvals import eigenvalues_by_index
    from ..spectrum.sturm import omega2_counts

    pred = tuple(band_gaps(chain))
    n = chain.n
    rigid = chain.is_rigid
    if rigid:  # the tridiagonal pencil of rigid-body links: Sturm bisection
        from ..spectrum._rigid import rigid_eigenvalues

        def by_index(first: int, last: int) -> NDArray[np.float64]:
            return rigid_eigenvalues(chain, index_range=(first, last))[0]
    else:
        D, dl2 = chain.linear().ldl_factors

        def by_index(first: int, last: int) -> NDArray[np.float64]:
            return eigenvalues_by_index(D, dl2, np.arange(first, last), ldl=True)

    edges, inside = [], []
    for lo, hi in pred:
        c_lo, c_hi = (int(x) for x in omega2_counts(chain, np.array([lo * lo, hi * hi])))
        if n > LARGE_CHAIN and not rigid:
            edge, w_in = _large_chain_edges(D, dl2, lo * lo, hi * hi)
            edges.append(edge)
            inside.append(w_in)
            continue
        first, last = max(c_lo - 4, 0), min(c_hi + 4, n, c_lo + 40)
        w = np.sqrt(np.clip(by_index(first, last), 0, None))
        if w.size < 2:
            edges.append((float(w[0]) if w.size else 0.0, np.inf))
            inside.append(np.zeros(0))
            continue
        gaps_ = np.diff(w)
        delta = float(np.median(gaps_))
        isolated = np.zeros(w.size, dtype=bool)
        isolated[1:-1] = (gaps_[:-1] > 4 * delta) & (gaps_[1:] > 4 * delta)
        rest = w[~isolated]
        # the pole spacing that covers most of the predicted gap (the widest when none
        # does): in a short chain the window holds every pole, and the widest spacing
        # would be the same one for every gap
        overlap = np.minimum(rest[1:], hi) - np.maximum(rest[:-1], lo)
        j = int(np.argmax(overlap)) if overlap.max() > 0 else int(np.argmax(np.diff(rest)))
        a, b = float(rest[j]), float(rest[j + 1])
        edges.append((a, b))
        inside.append(w[isolated & (w > a) & (w < b)])
    return FiniteGaps(pred, tuple(edges), tuple(inside), chain.omega0)


@dataclass(frozen=True, repr=False)
class PoleEvolution(Result):
    """Normalised poles ``Omega_i`` of a chain against the payload ratio ``rho``."""

    rho: NDArray[np.float64]
    Omega: NDArray[np.float64]
    limit_gaps: tuple[tuple[float, float], ...]

    def to_xarray(self) -> Any:
        import xarray as xr

        return xr.Dataset(
            {"Omega": (("rho", "mode"), self.Omega, {"units": "1"})},
            coords={"rho": self.rho, "mode": np.arange(self.Omega.shape[1])},
        )

    def plot(self, ax: Any = None) -> Any:
        from ..plotting.bands import plot_pole_evolution

        return plot_pole_evolution(self, ax=ax)


def pole_evolution(chain: Chain, rhos: ArrayLike) -> PoleEvolution:
    """Poles over ``omega0`` of ``chain`` with its payload set to ``rho * m`` for each rho."""
    from ..model.rigid import require_point_masses

    require_point_masses(chain, "pole_evolution")
    r = np.atleast_1d(np.asarray(rhos, dtype=float))
    if (r <= 0).any() or not np.isfinite(r).all():
        raise ParameterError("rhos", "finite and > 0", rhos)
    out = np.empty((r.size, chain.n))
    for i, rho in enumerate(r):
        c = chain.with_(payload=rho * chain.reference_mass)
        out[i] = c.modes().Omega
    return PoleEvolution(r, out, tuple(band_gaps(chain.with_(payload=1.0)).Omega))
