"""Bloch dispersion, band gaps and the complex band structure of periodic chains.

The repeating cell of the large-payload equivalent lattice (:mod:`pendula.lattice.equivalent`) has
``p`` masses ``M_j``, stiffness diagonal ``D_j`` and springs ``k_j`` (``k_j`` couples ``j``
to ``j + 1``, the last to the next cell). Two independent algorithms:

* the Bloch eigenproblem ``K(beta) v = omega^2 M v`` (p x p, Hermitian) gives every branch
  ``omega_j(beta)``;
* the cell's transfer matrix ``T(omega)`` gives ``cos(beta) = trace(T) / 2``; where
  ``|trace / 2| > 1`` the frequency is in a gap and ``acosh(|trace| / 2)`` is the attenuation
  per cell (nepers): a chain of ``N`` cells isolates by about ``8.686 N acosh(|trace|/2)`` dB.

``beta`` is the wavenumber per cell in rad, ``0 <= beta <= pi``.

A chain with rigid-body links has no nearest-neighbour lattice of the paper's kind (its
``M^-1`` is not tridiagonal); :func:`dispersion`, :func:`band_gaps` and
:func:`complex_bands` then use its string lattice with inerters (:mod:`pendula.lattice.rigid`),
by the same two algorithms.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.errors import TooLargeError
from ..core.results import Result
from ..core.units import check_memory, check_unit, to_rad_s
from .rigid import rigid_bloch_frequencies, rigid_cell, rigid_half_trace

if TYPE_CHECKING:  # pragma: no cover
    from .equivalent import EquivalentLattice

__all__ = [
    "Dispersion",
    "dispersion",
    "bloch_frequencies",
    "half_trace",
    "ComplexBands",
    "complex_bands",
    "BandGaps",
    "band_gaps",
]


def _rigid(obj: Any) -> Any:
    """The rigid-body cell of a chain with rigid-body links, else None."""
    from ..model.chain import Chain

    if isinstance(obj, Chain) and obj.is_rigid:
        obj.linear()  # refuses numbers that overflow the solvers (Chain.linear)
        return rigid_cell(obj)
    return None


def _rigid_edges(cell: Any) -> NDArray[np.float64]:
    return np.sort(rigid_bloch_frequencies(cell, np.array([0.0, np.pi])), axis=0).T


def _lattice(obj: Any) -> EquivalentLattice:
    from ..model.chain import Chain
    from .equivalent import EquivalentLattice

    if isinstance(obj, EquivalentLattice):
        return obj
    if isinstance(obj, Chain):
        return obj.equivalent_lattice(exact=False)
    from ..core.errors import ParameterError

    raise ParameterError("chain", "a Chain or an EquivalentLattice", type(obj).__name__)


#: Longest cell (in links) for a Bloch analysis; longer "cells" mean no repeating pattern.
MAX_CELL = 512


def _check_period(lattice: EquivalentLattice) -> int:
    if lattice.period > MAX_CELL:
        from ..core.errors import ParameterError

        raise ParameterError(
            "chain",
            f"periodic with a cell of at most {MAX_CELL} links for a Bloch analysis",
            detail=f"its smallest repeating cell has {lattice.period} links",
        )
    return lattice.period


def bloch_frequencies(lattice: EquivalentLattice, beta: ArrayLike) -> NDArray[np.float64]:
    """Branches ``omega_j(beta)`` (rad/s), shape (len(beta), p), ascending in ``j``."""
    b = np.atleast_1d(np.asarray(beta, dtype=float))
    p = _check_period(lattice)
    D, k, M = lattice.cell_diagonal, lattice.cell_springs, lattice.cell_masses
    K = np.zeros((b.size, p, p), dtype=complex)
    idx = np.arange(p)
    K[:, idx, idx] = D
    phase = np.exp(1j * b)
    for j in range(p):
        jn = (j + 1) % p
        wrap = phase if j == p - 1 else np.ones_like(phase)
        K[:, j, jn] += -k[j] * wrap
        K[:, jn, j] += -k[j] * np.conj(wrap)
    s = 1 / np.sqrt(M)
    A = K * s[None, :, None] * s[None, None, :]
    w2 = np.linalg.eigvalsh(A)
    return np.sqrt(np.clip(w2, 0.0, None))


def half_trace(lattice: EquivalentLattice, omega: ArrayLike) -> NDArray[np.float64]:
    """``trace(T_cell(omega)) / 2`` from the cell's transfer matrix (``cos(beta)`` in a pass
    band)."""
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    D, k, M = lattice.cell_diagonal, lattice.cell_springs, lattice.cell_masses
    p = _check_period(lattice)
    # state (u_j, u_{j-1}) -> (u_{j+1}, u_j) from the row
    # k_{j-1} u_{j-1} - (D_j - w^2 M_j) u_j + k_j u_{j+1} = 0
    T = np.zeros((w.size, 2, 2))
    T[:, 0, 0] = 1.0
    T[:, 1, 1] = 1.0
    for j in range(p):
        a = (D[j] - w**2 * M[j]) / k[j]
        b = -k[j - 1] / k[j]
        Tj = np.zeros((w.size, 2, 2))
        Tj[:, 0, 0] = a
        Tj[:, 0, 1] = b
        Tj[:, 1, 0] = 1.0
        T = Tj @ T
    return np.asarray((T[:, 0, 0] + T[:, 1, 1]) / 2)


@dataclass(frozen=True)
class BandGaps:
    """Band gaps as ``(lower, upper)`` pairs in rad/s; iterate for the pairs.

    ``Omega`` and ``hz`` give the same pairs in the other units.
    """

    rad_s: tuple[tuple[float, float], ...]
    omega0: float

    def __iter__(self) -> Iterator[tuple[float, float]]:
        return iter(self.rad_s)

    def __len__(self) -> int:
        return len(self.rad_s)

    def __getitem__(self, i: int) -> tuple[float, float]:
        return self.rad_s[i]

    @property
    def Omega(self) -> list[tuple[float, float]]:  # noqa: N802 - the paper's symbol
        return [(lo / self.omega0, hi / self.omega0) for lo, hi in self.rad_s]

    @property
    def hz(self) -> list[tuple[float, float]]:
        return [(lo / (2 * np.pi), hi / (2 * np.pi)) for lo, hi in self.rad_s]

    def in_unit(self, unit: str) -> list[tuple[float, float]]:
        unit = check_unit(unit)
        return {"rad/s": list(self.rad_s), "hz": self.hz, "Omega": self.Omega}[unit]

    def _repr_html_(self) -> str:
        """The gaps in every unit as a compact HTML table (notebooks)."""
        from ..core.html import band_gaps_html

        return band_gaps_html(self)


def _edges(lattice: EquivalentLattice) -> NDArray[np.float64]:
    w = bloch_frequencies(lattice, np.array([0.0, np.pi]))
    return np.sort(w, axis=0).T  # (p, 2): each branch spans [min, max] of its end values


def _gaps_from_edges(edges: NDArray[np.float64], omega0: float) -> BandGaps:
    gaps = []
    tol = 1e-9 * max(float(edges.max()), omega0)
    # omega = sqrt(omega^2) carries an absolute error ~ sqrt(eps) * max: a zero-frequency
    # branch start is only resolved to that level
    if edges[0, 0] > 1e-6 * float(edges.max()):
        gaps.append((0.0, float(edges[0, 0])))
    for j in range(edges.shape[0] - 1):
        lo, hi = float(edges[j, 1]), float(edges[j + 1, 0])
        if hi - lo > tol:
            gaps.append((lo, hi))
    return BandGaps(tuple(gaps), omega0)


@dataclass(frozen=True, repr=False)
class Dispersion(Result):
    """Branches ``omega_j(beta)`` of a periodic lattice, with its band edges and gaps.

    Attributes
    ----------
    beta : ndarray (nbeta,)
        Wavenumber per cell, rad, from 0 to pi.
    omega : ndarray (nbeta, p)
        Frequencies, rad/s; column ``j`` is branch ``j`` (acoustic first).
    edges : ndarray (p, 2)
        Exact band edges (from beta = 0 and pi), rad/s.
    gaps : BandGaps
    """

    beta: NDArray[np.float64]
    omega: NDArray[np.float64]
    edges: NDArray[np.float64]
    gaps: BandGaps
    omega0: float
    classification: str

    @property
    def Omega(self) -> NDArray[np.float64]:  # noqa: N802
        return self.omega / self.omega0

    def __repr__(self) -> str:
        g = ", ".join(f"{lo:.4g}-{hi:.4g}" for lo, hi in self.gaps.Omega)
        return f"Dispersion({self.omega.shape[1]} branches, gaps (Omega): [{g}])"

    def to_xarray(self) -> Any:
        import xarray as xr

        return xr.Dataset(
            {
                "omega": (("beta", "branch"), self.omega, {"units": "rad/s"}),
                "Omega": (("beta", "branch"), self.Omega, {"units": "1"}),
                "edge_low": ("branch", self.edges[:, 0], {"units": "rad/s"}),
                "edge_high": ("branch", self.edges[:, 1], {"units": "rad/s"}),
            },
            coords={
                "beta": ("beta", self.beta, {"units": "rad", "long_name": "wavenumber per cell"}),
                "branch": np.arange(self.omega.shape[1]),
            },
            attrs={"omega0": self.omega0, "classification": self.classification},
        )

    def plot(self, ax: Any = None, *, unit: str = "Omega", **kw: Any) -> Any:
        """The band diagram (frequency against beta) with the gaps shaded."""
        from ..plotting.bands import plot_dispersion

        return plot_dispersion(self, ax=ax, unit=unit, **kw)


def dispersion(chain: Any, nbeta: int = 201) -> Dispersion:
    """Bloch dispersion of the large-payload equivalent lattice of a periodic chain.

    Parameters
    ----------
    chain : Chain or EquivalentLattice
        Any chain: its smallest repeating cell is found automatically.
    nbeta : int
        Number of wavenumbers from 0 to pi.

    Examples
    --------
    >>> from pendula import Chain, dispersion
    >>> d = dispersion(Chain.from_ratios(20, mu=0.25, rho=1e3))
    >>> [(round(lo, 4), round(hi, 4)) for lo, hi in d.gaps.Omega]
    [(1.4142, 2.8284)]
    """
    cell = _rigid(chain)
    nbeta = v.positive_int("nbeta", nbeta, minimum=2)
    if cell is not None:
        beta = np.linspace(0.0, np.pi, nbeta)
        edges = _rigid_edges(cell)
        return Dispersion(
            beta=beta,
            omega=rigid_bloch_frequencies(cell, beta),
            edges=edges,
            gaps=_gaps_from_edges(edges, cell.omega0),
            omega0=cell.omega0,
            classification=f"string lattice with inerters ({cell.period} nodes per cell)",
        )
    lat = _lattice(chain)
    p = int(np.size(lat.cell_masses))
    # the complex cell matrices (K, the scaled A and LAPACK's copy) and the branches
    try:
        check_memory(8.0 * nbeta * (6 * p * p + 2 * p + 2), f"dispersion (nbeta={nbeta})")
    except TooLargeError as exc:
        msg = str(exc).split("; use the")[0]
        raise TooLargeError(f"{msg}; ask for fewer wavenumbers (nbeta)") from None
    beta = np.linspace(0.0, np.pi, nbeta)
    w = bloch_frequencies(lat, beta)
    edges = _edges(lat)
    return Dispersion(
        beta=beta,
        omega=w,
        edges=edges,
        gaps=_gaps_from_edges(edges, lat.omega0),
        omega0=lat.omega0,
        classification=lat.classification,
    )


def band_gaps(chain: Any) -> BandGaps:
    """Band gaps of the large-payload lattice of ``chain`` as ``(lower, upper)`` rad/s.

    >>> from pendula import Chain
    >>> g = Chain.from_ratios(15, kappa=0.2, rho=1e3).band_gaps()
    >>> [(round(lo, 4), round(hi, 4)) for lo, hi in g.Omega]   # sqrt(2) .. sqrt(2 / kappa)
    [(1.4142, 3.1623)]
    """
    cell = _rigid(chain)
    if cell is not None:
        return _gaps_from_edges(_rigid_edges(cell), cell.omega0)
    lat = _lattice(chain)
    return _gaps_from_edges(_edges(lat), lat.omega0)


@dataclass(frozen=True, repr=False)
class ComplexBands(Result):
    """Complex band structure against frequency: ``beta = beta_real + i alpha`` per cell.

    ``alpha`` (nepers per cell) is zero in pass bands; ``beta_real`` is 0 or pi in gaps.
    """

    frequencies: NDArray[np.float64]
    unit: str
    omega: NDArray[np.float64]
    half_trace: NDArray[np.float64]
    omega0: float

    @property
    def alpha(self) -> NDArray[np.float64]:
        """Attenuation per cell, nepers."""
        return np.arccosh(np.maximum(np.abs(self.half_trace), 1.0))

    @property
    def beta_real(self) -> NDArray[np.float64]:
        """Real part of the wavenumber per cell, rad."""
        return np.arccos(np.clip(self.half_trace, -1.0, 1.0))

    @property
    def in_gap(self) -> NDArray[np.bool_]:
        return np.asarray(np.abs(self.half_trace) > 1.0)

    def isolation_db(self, ncells: int) -> NDArray[np.float64]:
        """Predicted attenuation of a chain of ``ncells`` cells, dB (<= 0)."""
        return -20.0 / np.log(10.0) * ncells * self.alpha

    def to_xarray(self) -> Any:
        import xarray as xr

        return xr.Dataset(
            {
                "alpha": ("frequency", self.alpha, {"units": "Np/cell"}),
                "beta_real": ("frequency", self.beta_real, {"units": "rad/cell"}),
                "omega": ("frequency", self.omega, {"units": "rad/s"}),
            },
            coords={"frequency": ("frequency", self.frequencies, {"units": self.unit})},
            attrs={"omega0": self.omega0},
        )

    def plot(self, ax: Any = None, **kw: Any) -> Any:
        from ..plotting.bands import plot_complex_bands

        return plot_complex_bands(self, ax=ax, **kw)


def complex_bands(chain: Any, frequencies: ArrayLike, unit: str = "rad/s") -> ComplexBands:
    """Attenuation per cell (and the real wavenumber) of the equivalent lattice at each
    frequency, from the cell's transfer matrix.

    >>> from pendula import Chain
    >>> from pendula.lattice.bands import complex_bands
    >>> cb = complex_bands(Chain.from_ratios(20, mu=0.25, rho=1e3), [1.0, 2.0], unit="Omega")
    >>> [round(float(a), 4) for a in cb.alpha]
    [0.0, 1.317]
    """
    cell = _rigid(chain)
    unit = check_unit(unit)
    f = v.frequencies("frequencies", frequencies)
    if cell is not None:
        w = to_rad_s(f, unit, cell.omega0)
        ht = rigid_half_trace(cell, w)
        return ComplexBands(frequencies=f, unit=unit, omega=w, half_trace=ht, omega0=cell.omega0)
    lat = _lattice(chain)
    w = to_rad_s(f, unit, lat.omega0)
    return ComplexBands(
        frequencies=f, unit=unit, omega=w, half_trace=half_trace(lat, w), omega0=lat.omega0
    )
