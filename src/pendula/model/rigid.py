"""Rigid-body links: the exact linear model in the joints' horizontal coordinates.

Link ``j`` (``j = 1`` at the cart) runs from joint ``j - 1`` (joint 0 is the cart) to joint
``j``, where its bob ``m_j`` is fixed; it has its own mass ``r_j``, its centre of mass at
``c_j l_j`` below its upper joint and moment of inertia ``J_j`` about it, and the bob a
moment of inertia ``B_j`` about its centre; the payload is a point mass on the last bob.

Linear structure (no approximation beyond small angles)
-------------------------------------------------------
In the horizontal displacements ``X_j`` of the joints (``X_0 = x``, the cart), link ``j``
has its centre of mass at ``(1 - c_j) X_{j-1} + c_j X_j`` and turns by
``phi_j = (X_{j-1} - X_j) / l_j``, so its kinetic energy is a 2x2 block on
``(X_{j-1}, X_j)``. Splitting each block into lumped node masses and a term on the
difference ``X_j - X_{j-1}``,

    M_X = diag(b) - Delta^T diag(e) Delta,   K_X = Delta^T diag(k) Delta,

with ``Delta`` the differences of neighbouring joints and

    b_i = m_i + c_i r_i + (1 - c_{i+1}) r_{i+1}    (node masses; payload in b_n),
    e_j = r_j c_j (1 - c_j) - (J_j + B_j) / l_j^2  (the links' inertial coupling),
    k_j = g T_j / l_j,  T_j = m_t + sum_{i>=j} m_i + sum_{i>j} r_i + c_j r_j.

``g T_j`` is the link's tension at its centre of mass: the second-order potential is
``1/2 sum_j g l_j T_j phi_j^2`` (the link's own weight counts at its centre of mass).
Both matrices are tridiagonal, and ``K_X - lambda M_X = Delta^T diag(k + lambda e) Delta -
lambda diag(b)``: the beaded string of node masses ``b`` and *frequency-dependent* springs
``kappa_j(lambda) = k_j + lambda e_j``. With zero link mass and inertia, ``e = 0`` and
``b = m``: the point-mass string exactly. In the offsets ``u = x 1 - X`` (``u_0 = 0``)

    M_u u'' + K_u u = b x'',    M_u = diag(b) - (Delta^T e Delta)_{11..nn},

with the forcing ``b = M_X 1`` (the inertia terms have zero row sums). In the angles
``u = L phi`` (``L`` lower triangular, ``L_ij = l_j``): ``M_phi = L^T M_u L`` (semiseparable
plus diagonal, dense), ``K_phi = diag(g l_j T_j)`` and ``f_phi = L^T b = (l_j T_j)``.

Every analysis stays O(n): a frequency response is one tridiagonal elimination of
``K_u - w^2 M_u`` (plus damping) per frequency, a Sturm count the number of negative pivots
of the ``LDL^T`` of ``K_u - lambda M_u`` (``M_u`` is positive definite: Sylvester's law of
inertia), computed as the string's continued fraction with ``kappa(lambda)``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..core import validate as v
from ..core.errors import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from .chain import Chain

__all__ = [
    "RIGID_FIELDS",
    "rigid_field",
    "RigidParts",
    "rigid_parts",
    "require_point_masses",
    "sphere_inertia",
    "rod_inertia",
]

#: The rigid-body fields: name -> (default, allowed range in words).
RIGID_FIELDS = {
    "link_masses": (0.0, "finite and >= 0 (kg)"),
    "link_centers": (
        0.5,
        "in [0, 1] (the centre of mass as a fraction of the link's length from its upper joint)",
    ),
    "link_inertias": (0.0, "finite and >= 0 (kg m^2, about the link's centre of mass)"),
    "bob_inertias": (0.0, "finite and >= 0 (kg m^2, about the bob's centre)"),
}


def _frozen(a: Any) -> NDArray[np.float64]:
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


def rigid_field(name: str, value: Any, n: int) -> NDArray[np.float64]:
    """A rigid-body field as a read-only array of length ``n``: a scalar is a zero-stride
    broadcast (no memory per link), a sequence is validated and copied.

    >>> rigid_field("link_centers", 0.25, 3).tolist()
    [0.25, 0.25, 0.25]
    >>> rigid_field("link_centers", [0.5, 1.5], 2)
    Traceback (most recent call last):
    ...
    pendula.core.errors.ParameterError: link_centers[1] must be in [0, 1] (the centre of mass \
as a fraction of the link's length from its upper joint) (got 1.5)
    """
    allowed = RIGID_FIELDS[name][1]
    if np.ndim(value) == 0:
        x = v.real_scalar(name, value, f"a number {allowed}")
        if not np.isfinite(x) or x < 0 or (name == "link_centers" and x > 1):
            raise ParameterError(name, allowed, value)
        return np.broadcast_to(np.float64(x), (n,))
    arr = v.finite_array(name, value)
    if arr.ndim != 1 or arr.size != n:
        raise ParameterError(
            name, f"a number or {n} values (one per link)", detail=f"got shape {arr.shape}"
        )
    bad = arr < 0
    if name == "link_centers":
        bad = bad | (arr > 1)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError(f"{name}[{i}]", allowed, float(arr[i]))
    return _frozen(arr)


def sphere_inertia(mass: Any, radius: Any) -> Any:
    """Moment of inertia of a solid sphere about its centre, ``2 m a^2 / 5`` (kg m^2)."""
    return 0.4 * np.asarray(mass, dtype=float) * np.asarray(radius, dtype=float) ** 2


def rod_inertia(mass: Any, length: Any) -> Any:
    """Moment of inertia of a thin uniform rod about its centre, ``r l^2 / 12`` (kg m^2)."""
    return np.asarray(mass, dtype=float) * np.asarray(length, dtype=float) ** 2 / 12.0


def _first_rigid_field(chain: Chain) -> tuple[str, Any]:
    for key in ("link_masses", "link_inertias", "bob_inertias"):
        arr = getattr(chain, key)
        if np.any(arr > 0):
            return key, float(arr[np.flatnonzero(arr > 0)[0]])
    return "link_masses", 0.0  # pragma: no cover - only called for rigid chains


#: Analyses that support rigid-body links (for the refusal's message).
SUPPORTED = (
    "modes, sturm_count, frequency_response and steady_state (every damping), "
    "band_gaps, dispersion, complex_bands, finite_gaps, analyze"
)


def require_point_masses(chain: Chain, analysis: str) -> None:
    """Refuse a chain with rigid-body links in an analysis that models point masses only
    (a clear error instead of a wrong answer).

    >>> from pendula import Chain
    >>> require_point_masses(Chain.uniform(2, payload=1.0), "simulate")   # fine
    >>> require_point_masses(Chain([1.0], 1.0, link_masses=0.1), "simulate")
    Traceback (most recent call last):
    ...
    pendula.core.errors.ParameterError: link_masses must be 0 for simulate (point-mass chains \
only; rigid-body links are supported by modes, sturm_count, frequency_response and \
steady_state (every damping), band_gaps, dispersion, complex_bands, finite_gaps, analyze) \
(got 0.1)
    """
    from .chain import Chain

    if not isinstance(chain, Chain):
        raise ParameterError("chain", f"a pendula Chain for {analysis}", chain)
    if chain.is_rigid:
        key, val = _first_rigid_field(chain)
        raise ParameterError(
            key, f"0 for {analysis} (point-mass chains only; rigid-body links are supported "
            f"by {SUPPORTED})", val,
        )  # fmt: skip


class RigidParts:
    """The tridiagonal pieces of a rigid-body chain's linear model (SI units; see the
    module docstring): node masses ``b``, springs ``k``, couplings ``e``, the tridiagonal
    ``M_u`` and the angle-coordinate ``K_phi``, ``f_phi``.

    Examples
    --------
    >>> from pendula import Chain
    >>> p = Chain([1.0, 1.0], 1.0, g=10.0, link_masses=0.6).linear().rigid
    >>> p.b.tolist(), p.k.tolist()    # b = m + r/2 + r/2 (last: m + r/2)
    ([1.6, 1.3], [29.0, 13.0])
    >>> [round(float(x), 12) for x in p.e]   # r c (1 - c) = 0.15
    [0.15, 0.15]
    """

    def __init__(self, chain: Chain) -> None:
        ell = chain.lengths
        r = np.asarray(chain.link_masses, dtype=float)
        c = np.asarray(chain.link_centers, dtype=float)
        inertia = np.asarray(chain.link_inertias, dtype=float) + np.asarray(
            chain.bob_inertias, dtype=float
        )
        m = chain.point_masses
        below = np.concatenate((r[1:] * (1 - c[1:]), [0.0]))
        #: node masses, kg
        self.b = m + c * r + below
        #: inertial coupling of each link, kg (may be negative)
        self.e = r * c * (1 - c) - inertia / ell**2
        rest = np.concatenate((np.cumsum(r[::-1])[::-1][1:], [0.0]))  # sum_{i>j} r_i
        #: ``T_j``: the mass whose weight is the link's tension at its centre of mass, kg
        self.tension_mass = chain.hanging_masses + rest + c * r
        #: springs ``g T_j / l_j``, N/m
        self.k = chain.g * self.tension_mass / ell
        nxt = lambda a: np.concatenate((a[1:], [0.0]))  # noqa: E731
        rot = inertia / ell**2
        #: diagonal of ``M_u`` (positive terms only), kg
        self.mass_diagonal = m + r * c**2 + rot + nxt(r * (1 - c) ** 2 + rot)
        #: off-diagonal ``M_u[j-1, j] = e_j`` (j = 2..n), kg
        self.mass_offdiagonal = self.e[1:].copy()
        #: ``K_phi`` (diagonal), N m
        self.stiffness = chain.g * ell * self.tension_mass
        #: ``f_phi = L^T b``, kg m
        self.forcing = ell * self.tension_mass
        self.lengths = ell
        for a in (self.b, self.e, self.tension_mass, self.k, self.mass_diagonal):
            a.setflags(write=False)

    @property
    def n(self) -> int:
        return int(self.b.size)

    def mass_banded(self) -> NDArray[np.float64]:
        """``M_u`` in LAPACK upper banded storage (2, n)."""
        ab = np.zeros((2, self.n))
        ab[0, 1:] = self.mass_offdiagonal
        ab[1] = self.mass_diagonal
        return ab

    def stiffness_banded(self) -> NDArray[np.float64]:
        """``K_u`` in LAPACK upper banded storage (2, n)."""
        ab = np.zeros((2, self.n))
        ab[0, 1:] = -self.k[1:]
        ab[1] = self.k + np.concatenate((self.k[1:], [0.0]))
        return ab

    def dense(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Dense ``(M_u, K_u)`` (tests and small chains only)."""
        from ..core.units import check_memory

        n = self.n
        check_memory(16.0 * n * n, f"the dense {n}x{n} matrices")
        o = self.mass_offdiagonal
        M = np.diag(self.mass_diagonal) + np.diag(o, 1) + np.diag(o, -1)
        ko = -self.k[1:]
        K = np.diag(self.k + np.concatenate((self.k[1:], [0.0]))) + np.diag(ko, 1) + np.diag(ko, -1)
        return M, K

    def mass_matrix_phi(self) -> NDArray[np.float64]:
        """Dense ``M_phi = L^T M_u L`` (small chains)."""
        M, _ = self.dense()
        L = np.tril(np.broadcast_to(self.lengths, (self.n, self.n)))
        return np.asarray(L.T @ M @ L)


def rigid_parts(chain: Chain) -> RigidParts:
    """The chain's :class:`RigidParts` (shared with its linear model)."""
    return chain.linear().rigid
