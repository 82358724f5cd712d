"""The paper's equivalent lattice (the "pseudo unit cell") of any chain.

Multiplying the linear equations by ``M^-1`` and writing ``psi = K phi`` gives

    K^-1 psi'' + M^-1 psi = (x'' / l_1) e_1,

so ``M^-1`` (tridiagonal) plays the role of a stiffness matrix and ``K^-1`` (diagonal) of a
mass matrix. Scaled to physical units with the reference mass ``m``, length ``l`` and
frequency ``omega0`` (see :class:`pendula.Chain`):

* stiffness matrix ``K_eq = m omega0^2 (m l^2 M^-1)`` (N/m),
* masses ``M_eq,i = m (omega0^2 l / g)(m / S_i)(l / l_i)`` (kg); in the large-payload limit
  (``S_i -> m_t``, ``1 / (m_n + m_t) -> 0``) ``M_eq,i = m l / l_i``.

Nearest-neighbour springs are read off the off-diagonals, grounded (foundation) springs off
the row sums, and the boundary springs are what the end rows add to the periodic foundation.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..core.errors import ParameterError
from ..core.results import Result

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["EquivalentLattice", "equivalent_lattice", "detect_period"]


def detect_period(
    masses: NDArray[np.float64],
    lengths: NDArray[np.float64],
    rtol: float = 1e-12,
    max_checks: int = 64,
) -> int:
    """The smallest ``p`` such that masses and lengths repeat with period ``p`` (payload
    excluded); ``n`` for a chain with no repeating pattern.

    Candidate periods are those whose first entries match; at most ``max_checks`` of them
    are checked in full (O(n) each), so aperiodic chains cost O(n) too.

    >>> import numpy as np
    >>> detect_period(np.array([1.0, 2, 3, 1, 2, 3, 1]), np.ones(7))
    3
    """
    n = masses.size

    def close(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.bool_]:
        return np.asarray(np.abs(a - b) <= rtol * np.abs(b))

    first = close(masses[1:], masses[0]) & close(lengths[1:], lengths[0])
    for p in (np.flatnonzero(first) + 1)[:max_checks]:
        if close(masses[p:], masses[: n - p]).all() and close(lengths[p:], lengths[: n - p]).all():
            return int(p)
    return n


@dataclass(frozen=True, repr=False)
class EquivalentLattice(Result):
    """A spring-mass lattice equivalent to a chain (SI units; ``*_nd`` views are over ``m``
    and ``m omega0^2``).

    Attributes
    ----------
    masses : ndarray (n,)
        Lattice masses, kg.
    springs : ndarray (n-1,)
        Nearest-neighbour springs between lattice masses ``i`` and ``i+1``, N/m (may be
        negative).
    foundation : ndarray (n,)
        Total grounded spring at each mass (row sums of the stiffness matrix), N/m.
    diagonal : ndarray (n,)
        Diagonal of the stiffness matrix, N/m.
    period : int
        Number of links in the smallest repeating cell of the chain.
    cell_masses, cell_springs, cell_foundation : ndarray (period,)
        The repeating cell of the large-payload lattice, read off its interior.
        ``cell_springs[j]`` couples cell mass ``j`` to ``j + 1`` (the last to the next cell).
    boundary : (float, float)
        Boundary springs at the top and bottom: what the end rows add to the periodic
        foundation, N/m (``k_eta`` and ``k_xi`` in the paper's case III).
    exact : bool
        True for the graded lattice of the finite payload, False for the large-payload limit.
    """

    masses: NDArray[np.float64]
    springs: NDArray[np.float64]
    foundation: NDArray[np.float64]
    diagonal: NDArray[np.float64]
    period: int
    cell_masses: NDArray[np.float64]
    cell_springs: NDArray[np.float64]
    cell_foundation: NDArray[np.float64]
    cell_diagonal: NDArray[np.float64]
    boundary: tuple[float, float]
    exact: bool
    reference_mass: float
    omega0: float
    _chain: Chain | None = field(default=None, repr=False, compare=False)

    @property
    def stiffness_unit(self) -> float:
        """``m omega0^2``, N/m: the unit of the non-dimensional springs."""
        return self.reference_mass * self.omega0**2

    def nd(self, name: str) -> NDArray[np.float64]:
        """A field in non-dimensional units (masses over ``m``, springs over ``m omega0^2``)."""
        val = np.asarray(getattr(self, name), dtype=float)
        scale = self.reference_mass if "masses" in name else self.stiffness_unit
        return val / scale

    @property
    def has_foundation(self) -> bool:
        """True when the periodic cell has grounded springs."""
        return bool(np.any(np.abs(self.cell_foundation) > 1e-9 * self.stiffness_unit))

    @property
    def foundation_cancels(self) -> bool:
        """True when the grounded springs leave a zero-frequency mode at ``beta = 0`` (the
        paper's case III: the negative foundation "neutralises" the positive one)."""
        from .bands import bloch_frequencies

        w = bloch_frequencies(self, np.array([0.0]))[0, 0]
        return bool(w < 1e-6 * self.omega0)

    @property
    def boundary_conditions(self) -> tuple[str, str]:
        """``"free"`` or ``"grounded"`` at the top and bottom ends."""
        tol = 1e-9 * self.stiffness_unit
        return tuple("free" if abs(b) <= tol else "grounded" for b in self.boundary)  # type: ignore[return-value]

    @property
    def classification(self) -> str:
        """The lattice type in words (as in the paper's Table 1)."""
        p = self.period
        from .bands import MAX_CELL

        if p > MAX_CELL:
            return f"no repeating cell shorter than {MAX_CELL} links (graded lattice)"
        rel = self.stiffness_unit * 1e-9
        masses_equal = np.allclose(self.cell_masses, self.cell_masses[0], rtol=1e-9)
        springs_equal = np.allclose(self.cell_springs, self.cell_springs[0], rtol=1e-9, atol=rel)
        if p == 1:
            kind = "monatomic lattice"
        else:
            name = "diatomic" if p == 2 else f"{p}-atomic"
            parts = []
            if self.has_foundation:
                parts.append("elastic foundation")
            if not springs_equal:
                parts.append("alternating stiffnesses" if p == 2 else "varying stiffnesses")
            if not masses_equal:
                parts.append("alternating masses" if p == 2 else "varying masses")
            kind = f"{name} lattice" + (" with " + " and ".join(parts) if parts else "")
        if self.has_foundation:
            kind += " (foundation cancels)" if self.foundation_cancels else ""
        return kind

    def summary(self) -> dict[str, Any]:
        """The cell's constants, non-dimensional, as in the paper's Table 1."""
        cm, cs, cf = self.nd("cell_masses"), self.nd("cell_springs"), self.nd("cell_foundation")
        out: dict[str, Any] = {
            "classification": self.classification,
            "period": self.period,
            "boundary_conditions": "-".join(self.boundary_conditions),
            "cell_masses": cm.tolist(),
            "cell_springs": cs.tolist(),
            "cell_foundation": cf.tolist(),
            "boundary_springs": [b / self.stiffness_unit for b in self.boundary],
        }
        if self._chain is not None:
            st = self.string_picture()
            out["string_cell_masses"] = st.nd("cell_masses").tolist()
            out["string_cell_springs"] = st.nd("cell_springs").tolist()
        if self.period == 2:
            out["stiffness_ratio"] = cs[0] / cs[1]
            out["mass_ratio"] = cm[1] / cm[0]
            if self.has_foundation:
                out["foundation_ratio"] = cf[1] / cf[0]
        return out

    def __repr__(self) -> str:
        return (
            f"EquivalentLattice({self.classification}, period={self.period}, "
            f"{'exact' if self.exact else 'large-payload'}, n={self.masses.size})"
        )

    def string_picture(self) -> EquivalentLattice:
        """The beaded-string picture of the same chain (PHYSICS.md): bead masses ``m_i``
        joined by springs ``k_j = g S_j / l_j`` (``g m_t / l_j`` in the large-payload
        limit), fixed at the cart. Case II is then a diatomic *mass* lattice and case III a
        diatomic *spring* lattice; both pictures have the same frequencies."""
        assert self._chain is not None
        c = self._chain
        tension = c.g * (c.hanging_masses if self.exact else np.full(c.n, c.payload))
        k = tension / c.lengths
        m = c.point_masses if self.exact else c.masses
        nxt = np.concatenate((k[1:], [0.0]))
        p = self.period
        ck = (c.g * c.payload if c.payload > 0 else c.g) / c.lengths[:p]
        cm = c.masses[:p]
        cell_springs = np.roll(ck, -1)  # bead j to j+1: k_{j+1}
        cell_diag = ck + cell_springs
        return EquivalentLattice(
            masses=m,
            springs=k[1:],
            foundation=np.concatenate(([k[0]], np.zeros(c.n - 1))),
            diagonal=k + nxt,
            period=p,
            cell_masses=cm,
            cell_springs=cell_springs,
            cell_foundation=np.zeros(p),
            cell_diagonal=cell_diag,
            boundary=(float(k[0]), 0.0),
            exact=self.exact,
            reference_mass=self.reference_mass,
            omega0=self.omega0,
            _chain=None,
        )

    def stiffness_matrix_banded(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(diagonal, off-diagonal)`` of the lattice stiffness matrix, N/m."""
        return self.diagonal, -self.springs

    def to_xarray(self) -> Any:
        import xarray as xr

        n = self.masses.size
        return xr.Dataset(
            {
                "mass": ("site", self.masses, {"units": "kg"}),
                "foundation": ("site", self.foundation, {"units": "N/m"}),
                "spring": ("bond", self.springs, {"units": "N/m"}),
                "cell_mass": ("cell_site", self.cell_masses, {"units": "kg"}),
                "cell_spring": ("cell_site", self.cell_springs, {"units": "N/m"}),
                "cell_foundation": ("cell_site", self.cell_foundation, {"units": "N/m"}),
            },
            coords={
                "site": np.arange(1, n + 1),
                "bond": np.arange(1, n),
                "cell_site": np.arange(1, self.period + 1),
            },
            attrs={
                "classification": self.classification,
                "boundary_top": self.boundary[0],
                "boundary_bottom": self.boundary[1],
                "exact": int(self.exact),
                "omega0": self.omega0,
            },
        )

    def plot(self, ax: Any = None) -> Any:
        """A schematic of the lattice's first cells: masses, springs and foundations."""
        from ..plotting.lattice import plot_lattice

        return plot_lattice(self, ax=ax)


def _stiffness_and_masses(
    chain: Chain, exact: bool
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    m, l, w0 = chain.reference_mass, chain.reference_length, chain.omega0
    unit = m * w0**2 * m * l**2
    masses = chain.masses if not exact else chain.point_masses
    inv = 1.0 / masses
    if not exact:
        inv = inv.copy()
        inv[-1] = 0.0  # infinite payload
    prev = np.concatenate(([0.0], inv[:-1]))
    diag = unit * (prev + inv) / chain.lengths**2
    off = -unit / (masses[:-1] * chain.lengths[:-1] * chain.lengths[1:])
    if exact:
        lat_m = m * (w0**2 * l / chain.g) * (m / chain.hanging_masses) * (l / chain.lengths)
    else:
        lat_m = m * l / chain.lengths
    return diag, off, lat_m


def equivalent_lattice(chain: Chain, exact: bool = False) -> EquivalentLattice:
    """The equivalent spring-mass lattice of ``chain``.

    Parameters
    ----------
    chain : Chain
        Needs a payload (> 0) for the large-payload limit.
    exact : bool
        The graded lattice of the actual payload (its masses vary with the hanging mass
        ``S_i``) instead of the large-payload limit.

    Examples
    --------
    >>> from pendula import Chain
    >>> lat = Chain.from_ratios(15, kappa=0.2, rho=1e3).equivalent_lattice()
    >>> lat.classification
    'diatomic lattice with elastic foundation and alternating masses (foundation cancels)'
    >>> [round(float(x), 6) for x in lat.nd("cell_foundation")]  # k1 = 2k(kappa-1), k2 = -k1/kappa
    [-8.0, 40.0]
    """
    if chain.is_rigid:
        from ..model.rigid import require_point_masses

        require_point_masses(
            chain, "the paper's equivalent lattice (M^-1 is not tridiagonal with rigid-body "
            "links; see pendula.lattice.rigid.rigid_cell)",
        )  # fmt: skip
    if chain.payload <= 0 and not exact:
        raise ParameterError("payload", "> 0 for the large-payload equivalent lattice", 0.0)
    diag, off, lat_m = _stiffness_and_masses(chain, exact)
    n = chain.n
    rowsum = diag.copy()
    rowsum[:-1] += off
    rowsum[1:] += off
    p = detect_period(chain.masses, chain.lengths)
    # the repeating cell of the large-payload lattice, from the pattern (cyclic indices):
    # the interior rows of K_eq repeat with the period of the masses and lengths
    cm, cl = chain.masses[:p], chain.lengths[:p]
    unit = chain.reference_mass * chain.omega0**2 * chain.reference_mass * chain.reference_length**2
    cell_diag = unit * (1 / np.roll(cm, 1) + 1 / cm) / cl**2
    cell_springs = unit / (cm * cl * np.roll(cl, -1))
    cell_masses = chain.reference_mass * chain.reference_length / cl
    cell_found = cell_diag - cell_springs - np.roll(cell_springs, 1)
    period_found = cell_found[np.arange(n) % p]
    boundary = (float(rowsum[0] - period_found[0]), float(rowsum[-1] - period_found[-1]))
    return EquivalentLattice(
        masses=lat_m,
        springs=-off,
        foundation=rowsum,
        diagonal=diag,
        period=p,
        cell_masses=cell_masses,
        cell_springs=cell_springs,
        cell_foundation=cell_found,
        cell_diagonal=cell_diag,
        boundary=boundary,
        exact=exact,
        reference_mass=chain.reference_mass,
        omega0=chain.omega0,
        _chain=chain,
    )
