"""The equivalent lattice and band gaps of chains with rigid-body links.

The paper's lattice (:mod:`pendula.lattice.equivalent`; Al Ba'ba'a, Callanan & Nouh 2019,
Section 2, and PHYSICS.md) reads springs off ``M^-1``, which is tridiagonal only for point
masses. With rigid-body links pendula uses the beaded-string picture instead, which stays
nearest-neighbour (:mod:`pendula.model.rigid`): ``K_u - w^2 M_u = Delta^T diag(kappa(w))
Delta - w^2 diag(b)``.

The pseudo unit cell
--------------------
Node ``j`` (joint ``j``, bob ``j``) carries the mass ``b_j = m_j + c_j r_j + (1 - c_{j+1})
r_{j+1}``: its bob and the shares of the two links' masses. Bond ``j`` (link ``j``, from
node ``j - 1`` to node ``j``) is a spring ``k_j`` *in parallel with an inerter* of
inertance ``d_j = -e_j = (J_j + B_j) / l_j^2 - r_j c_j (1 - c_j)`` (a two-terminal element
whose force is ``d (X_{j-1}'' - X_j'')``; Smith, IEEE Trans. Autom. Control 47, 2002): its
dynamic stiffness is ``kappa_j(w) = k_j - w^2 d_j``. This is the inertial coupling between
neighbours the point-mass lattice lacks: the rotary inertia of the link and of the bob
(``d > 0``) softens each bond with frequency; the link's mass, lumped half to each end
instead of spread along it, is corrected by ``-r c (1 - c)`` (a uniform rod: ``d = -r/6``,
since ``J = r l^2 / 12``). In the large-payload limit ``k_j = g m_t / l_j`` (every tension
the payload's weight), as for point masses; ``d = r = 0`` is the point-mass string, whose
gaps are the paper's (``sqrt(2) .. sqrt(2 / mu)`` for case II).

Closed forms
------------
Bloch waves ``u_{j+p} = exp(i beta) u_j`` of a cell of ``p`` nodes solve ``K(beta) v = w^2
M(beta) v`` (``M(beta)`` Hermitian positive definite: a sum of the links' positive
semidefinite blocks and the bobs). For ``p = 1`` (uniform links): ``2 kappa (1 - cos beta)
= w^2 b``, a single band up to ``w^2 = 4 k / (b + 4 d)`` at ``beta = pi``. For ``p = 2``:

    (kappa_1 + kappa_2 - w^2 b_1)(kappa_1 + kappa_2 - w^2 b_2)
        = kappa_1^2 + kappa_2^2 + 2 kappa_1 kappa_2 cos beta,

so at ``beta = 0`` the optical band's top is ``w^2 = (k_1 + k_2) / (b_1 b_2 / (b_1 + b_2)
+ d_1 + d_2)`` and at ``beta = pi`` the gap edges are the roots ``x = w^2`` of

    x^2 [4 d_1 d_2 + (d_1 + d_2)(b_1 + b_2) + b_1 b_2]
        - x [4 (k_1 d_2 + k_2 d_1) + (k_1 + k_2)(b_1 + b_2)] + 4 k_1 k_2 = 0;

for equal bonds (``k_1 = k_2 = k``, ``d_1 = d_2 = d``) they factor:
``w^2 = 2 k / (b_1 + 2 d)`` and ``2 k / (b_2 + 2 d)``. With ``d = r = 0`` and ``b_2 = mu
b_1`` these are the paper's ``Omega^2 = 2`` and ``2 / mu``. Rotary inertia (``d > 0``)
lowers both edges; link mass adds to ``b`` and, through ``-r c (1 - c)``, raises them.
For any cell the edges are the eigenvalues at ``beta = 0`` and ``pi``
(:func:`rigid_bloch_frequencies`), and ``cos beta = trace(T_cell(w)) / 2`` from the cell's
transfer matrix (:func:`rigid_half_trace`), the row ``-kappa_j u_{j-1} + (kappa_j +
kappa_{j+1} - w^2 b_j) u_j - kappa_{j+1} u_{j+1} = 0``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.errors import ParameterError
from .equivalent import detect_period

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = [
    "RigidCell",
    "rigid_cell",
    "rigid_period",
    "rigid_bloch_frequencies",
    "rigid_half_trace",
    "diatomic_edges",
]


def rigid_period(chain: Chain, max_checks: int = 64) -> int:
    """The smallest period of masses, lengths and every rigid-body field together (``n``
    when there is none). The last bob's inertia is left out, as the payload is: a payload
    fixed to the last bob adds its own inertia there."""
    n = chain.n
    p0 = detect_period(chain.masses, chain.lengths)
    fields = [np.asarray(getattr(chain, k)) for k in ("link_masses", "link_centers")]
    fields += [np.asarray(chain.link_inertias), np.asarray(chain.bob_inertias)[:-1]]
    for p in range(p0, n, p0):
        if p > p0 * max_checks:
            break
        ok = True
        for a in fields:
            m = a.size
            if a.strides != (0,) and not np.allclose(a[p:], a[: m - p], rtol=1e-12, atol=0):
                ok = False
                break
        if ok and np.allclose(chain.masses[p:], chain.masses[: n - p], rtol=1e-12, atol=0):
            if np.allclose(chain.lengths[p:], chain.lengths[: n - p], rtol=1e-12, atol=0):
                return p
    return n


@dataclass(frozen=True)
class RigidCell:
    """The repeating cell of a rigid-body chain's large-payload string lattice: node masses
    ``b`` (kg), bond springs ``k`` (N/m, ``k[j]`` joins node ``j - 1`` to node ``j``) and
    bond inertances ``d`` (kg; the inerter in parallel with each spring)."""

    b: NDArray[np.float64]
    k: NDArray[np.float64]
    d: NDArray[np.float64]
    omega0: float
    reference_mass: float = 1.0

    @property
    def period(self) -> int:
        return int(self.b.size)

    @property
    def classification(self) -> str:
        return f"string lattice with inerters ({self.period} node(s) per cell)"

    def summary(self) -> dict[str, Any]:
        """The cell's constants over ``m`` and ``m omega0^2``, in the keys of
        :meth:`pendula.EquivalentLattice.summary` (no foundation: the string is fixed at
        the cart only), plus ``cell_inertances`` (over ``m``)."""
        m = self.reference_mass
        unit = m * self.omega0**2
        return {
            "classification": self.classification,
            "period": self.period,
            "boundary_conditions": "fixed (cart)-free",
            "cell_masses": (self.b / m).tolist(),
            "cell_springs": (self.k / unit).tolist(),
            "cell_foundation": [0.0] * self.period,
            "boundary_springs": [0.0, 0.0],
            "cell_inertances": (self.d / m).tolist(),
        }

    def bond_stiffness(self, omega: ArrayLike) -> NDArray[np.float64]:
        """``kappa_j(w) = k_j - w^2 d_j``, shape (len(omega), p)."""
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        return self.k[None, :] - (w**2)[:, None] * self.d[None, :]


def rigid_cell(chain: Chain) -> RigidCell:
    """The large-payload cell of ``chain`` (which needs a payload and a repeating cell of
    at most :data:`pendula.lattice.bands.MAX_CELL` links).

    >>> from pendula import Chain
    >>> c = Chain.periodic(8, [1.0, 0.25], 1.0, payload=1e3, link_masses=1e-3)
    >>> cell = rigid_cell(c)
    >>> cell.period, [round(float(x), 6) for x in cell.b], [round(float(x), 6) for x in cell.d]
    (2, [1.001, 0.251], [-0.00025, -0.00025])
    """
    from .bands import MAX_CELL

    if chain.payload <= 0:
        raise ParameterError("payload", "> 0 for the large-payload lattice", chain.payload)
    p = rigid_period(chain)
    if p > MAX_CELL:
        raise ParameterError(
            "chain",
            f"periodic with a cell of at most {MAX_CELL} links for a Bloch analysis",
            detail=f"its smallest repeating cell (rigid-body fields included) has {p} links",
        )
    ell = chain.lengths[:p]
    r = np.asarray(chain.link_masses[:p], dtype=float)
    c = np.asarray(chain.link_centers[:p], dtype=float)
    inertia = np.asarray(chain.link_inertias[:p], dtype=float) + np.asarray(
        chain.bob_inertias[:p], dtype=float
    )
    b = chain.masses[:p] + c * r + np.roll(r * (1 - c), -1)
    d = inertia / ell**2 - r * c * (1 - c)
    k = chain.g * chain.payload / ell
    return RigidCell(b=b, k=k, d=d, omega0=chain.omega0, reference_mass=chain.reference_mass)


def rigid_bloch_frequencies(cell: RigidCell, beta: ArrayLike) -> NDArray[np.float64]:
    """Branches ``omega_j(beta)`` (rad/s), shape (len(beta), p), ascending: the Hermitian
    generalized eigenproblem ``K(beta) v = w^2 M(beta) v`` of the cell.

    >>> import numpy as np
    >>> cell = RigidCell(np.array([1.0, 0.25]), np.array([1.0, 1.0]), np.zeros(2), 1.0)
    >>> w = rigid_bloch_frequencies(cell, [np.pi])[0]
    >>> [round(float(x), 6) for x in w ** 2]   # 2 k / b_1 and 2 k / b_2
    [2.0, 8.0]
    """
    from scipy.linalg import eigh

    b_ = np.atleast_1d(np.asarray(beta, dtype=float))
    p = cell.period
    out = np.empty((b_.size, p))
    for i, beta_i in enumerate(b_):
        K = np.zeros((p, p), dtype=complex)
        M = np.diag(cell.b).astype(complex)
        for j in range(p):  # bond j joins node j - 1 (previous cell for j = 0) to node j
            a = (j - 1) % p
            ph = np.exp(-1j * beta_i) if j == 0 else 1.0  # u_{a} seen from node j
            for A, s in ((K, cell.k[j]), (M, cell.d[j])):
                # s |u_j - u_a|^2 with u_a = ph v_a (M_X = diag(b) + Delta^T d Delta)
                A[j, j] += s
                A[a, a] += s
                A[j, a] -= s * ph
                A[a, j] -= s * np.conj(ph)
        w2 = eigh(K, M, eigvals_only=True)
        out[i] = np.sqrt(np.clip(w2, 0.0, None))
    return out


def rigid_half_trace(cell: RigidCell, omega: ArrayLike) -> NDArray[np.float64]:
    """``trace(T_cell(w)) / 2`` (``cos beta`` in a pass band; ``|.| > 1`` in a gap) from
    the cell's transfer matrix with the frequency-dependent bonds ``kappa(w)``."""
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    kap = cell.bond_stiffness(w)  # (nw, p)
    p = cell.period
    T = np.zeros((w.size, 2, 2))
    T[:, 0, 0] = 1.0
    T[:, 1, 1] = 1.0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for j in range(p):
            kj, kn = kap[:, j], kap[:, (j + 1) % p]
            Tj = np.zeros((w.size, 2, 2))
            # state (u_j, u_{j-1}) -> (u_{j+1}, u_j)
            Tj[:, 0, 0] = (kj + kn - w**2 * cell.b[j]) / kn
            Tj[:, 0, 1] = -kj / kn
            Tj[:, 1, 0] = 1.0
            T = Tj @ T
        return np.asarray((T[:, 0, 0] + T[:, 1, 1]) / 2)


def diatomic_edges(cell: RigidCell) -> tuple[float, float, float]:
    """The closed forms of a two-node cell (module docstring), rad/s: the acoustic band's
    top and the optical band's bottom at ``beta = pi`` (the gap), and the optical top at
    ``beta = 0``."""
    if cell.period != 2:
        raise ParameterError("cell", "a two-node cell (period 2)", cell.period)
    (b1, b2), (k1, k2), (d1, d2) = cell.b, cell.k, cell.d
    qa = 4 * d1 * d2 + (d1 + d2) * (b1 + b2) + b1 * b2
    qb = 4 * (k1 * d2 + k2 * d1) + (k1 + k2) * (b1 + b2)
    qc = 4 * k1 * k2
    disc = np.sqrt(qb * qb - 4 * qa * qc)
    big = (qb + disc) / (2 * qa)  # and the other root without cancellation
    lo, hi = sorted((2 * qc / (qb + disc), big))
    top = (k1 + k2) / (b1 * b2 / (b1 + b2) + d1 + d2)
    return float(np.sqrt(lo)), float(np.sqrt(hi)), float(np.sqrt(top))
