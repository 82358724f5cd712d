"""The exact linear model of a chain and its tridiagonal structure.

The linearised equations of motion (the paper's Eq. 10) are

    M phi'' + K phi = f x'',   M_ij = l_i l_j S_max(i,j),  K = diag(g l_i S_i),  f_i = l_i S_i.

``M`` is dense but its inverse is tridiagonal for any masses and lengths:

    (M^-1)_ii = (1/m_{i-1} + 1/m_i) / l_i^2   (1/m_0 = 0),
    (M^-1)_i,i+1 = -1 / (m_i l_i l_{i+1}),

with the payload included in ``m_n``; and ``M^-1 f = e_1 / l_1``. In the horizontal offsets
``u_i = sum_{j<=i} l_j phi_j`` the chain is a beaded string, ``m (u'' - x'') + K_u u = 0``,
with bead masses ``m_i`` and springs ``k_j = g S_j / l_j`` fixed at the cart. pendula never
inverts ``M`` numerically: for a heavy payload it is nearly of rank one.

A chain with rigid-body links (:attr:`pendula.Chain.is_rigid`) has the tridiagonal pencil of
:mod:`pendula.model.rigid` instead (:attr:`LinearModel.rigid`); ``stiffness``, ``forcing``
and ``mass_matrix`` hold for both, the point-mass forms (``M^-1``, the beaded string) refuse
a rigid chain.
"""

from __future__ import annotations

from functools import cached_property
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.units import check_memory

if TYPE_CHECKING:  # pragma: no cover
    from .chain import Chain

__all__ = ["LinearModel", "angles_to_offsets", "offsets_to_angles", "to_banded"]

_T = TypeVar("_T")


class _shared(cached_property[_T]):  # noqa: N801 - used as a decorator
    """A cached property whose arrays are read-only: a chain keeps its model, and every
    analysis of that chain shares these arrays."""

    def __get__(self, instance: Any, owner: Any = None) -> Any:
        value = super().__get__(instance, owner)
        if instance is not None:
            for a in value if isinstance(value, tuple) else (value,):
                if isinstance(a, np.ndarray):
                    a.setflags(write=False)
        return value


def angles_to_offsets(phi: ArrayLike, lengths: ArrayLike) -> NDArray[np.float64]:
    """Horizontal offsets ``u_i = sum_{j<=i} l_j phi_j`` along the last axis."""
    return np.cumsum(np.asarray(phi) * np.asarray(lengths), axis=-1)


def offsets_to_angles(u: ArrayLike, lengths: ArrayLike) -> NDArray[np.float64]:
    """Angles ``phi_i = (u_i - u_{i-1}) / l_i`` (``u_0 = 0``) along the last axis."""
    u = np.asarray(u)
    d = np.diff(u, axis=-1, prepend=np.zeros_like(u[..., :1]))
    return d / np.asarray(lengths)


def to_banded(S: Any, lower: int, upper: int) -> NDArray[np.float64]:
    """LAPACK banded storage ``ab[upper + i - j, j] = S[i, j]`` of a sparse matrix, keeping
    the entries within ``lower`` sub- and ``upper`` super-diagonals (duplicates summed).

    ``upper=0`` gives the lower storage of :func:`scipy.linalg.cholesky_banded`."""
    S = S.tocoo()
    keep = (S.row - S.col <= lower) & (S.col - S.row <= upper)
    r, c = S.row[keep], S.col[keep]
    ab = np.zeros((lower + upper + 1, S.shape[1]))
    np.add.at(ab, (upper + r - c, c), S.data[keep])
    return ab


class LinearModel:
    """The exact linearised model of a :class:`~pendula.Chain`.

    Examples
    --------
    >>> from pendula import Chain
    >>> lin = Chain.uniform(3, payload=0.0).linear()
    >>> lin.minv_diagonal.tolist(), lin.minv_offdiagonal.tolist()
    ([1.0, 2.0, 2.0], [-1.0, -1.0])
    >>> lin.mass_matrix().tolist()
    [[3.0, 2.0, 1.0], [2.0, 2.0, 1.0], [1.0, 1.0, 1.0]]
    """

    def __init__(self, chain: Chain) -> None:
        self.chain = chain
        self.is_rigid = chain.is_rigid

    def _point_mass(self, what: str) -> None:
        if self.is_rigid:
            from .rigid import require_point_masses

            require_point_masses(self.chain, f"LinearModel.{what} (the point-mass form)")

    @cached_property
    def rigid(self) -> Any:
        """The rigid-body pieces (:class:`pendula.model.rigid.RigidParts`); for a point-mass
        chain they reduce to the beaded string (``e = 0``, ``b = m``)."""
        from .rigid import RigidParts

        return RigidParts(self.chain)

    # --------------------------------------------------------------- phi form
    @_shared
    def stiffness(self) -> NDArray[np.float64]:
        """Diagonal of ``K``: ``g l_i S_i`` (rigid links: ``g l_i T_i``), N m."""
        c = self.chain
        if self.is_rigid:
            return np.array(self.rigid.stiffness)
        return c.g * c.lengths * c.hanging_masses

    @_shared
    def forcing(self) -> NDArray[np.float64]:
        """``f``: ``l_i S_i`` (rigid links: ``l_i T_i``), kg m."""
        c = self.chain
        if self.is_rigid:
            return np.array(self.rigid.forcing)
        return c.lengths * c.hanging_masses

    @_shared
    def minv_diagonal(self) -> NDArray[np.float64]:
        """Diagonal of ``M^-1``, 1/(kg m^2)."""
        self._point_mass("minv_diagonal")
        m = self.chain.point_masses
        inv = 1.0 / m
        prev = np.concatenate(([0.0], inv[:-1]))
        return (prev + inv) / self.chain.lengths**2

    @_shared
    def minv_offdiagonal(self) -> NDArray[np.float64]:
        """Off-diagonal of ``M^-1`` (length n-1), 1/(kg m^2)."""
        self._point_mass("minv_offdiagonal")
        m = self.chain.point_masses
        ell = self.chain.lengths
        return -1.0 / (m[:-1] * ell[:-1] * ell[1:])

    def minv_banded(self) -> NDArray[np.float64]:
        """``M^-1`` in LAPACK upper banded storage (shape (2, n)), as for
        :func:`scipy.linalg.solveh_banded` / ``solve_banded((1, 1), ...)`` with the
        symmetric lower row obtained by ``ab[0, 1:]``."""
        ab = np.zeros((2, self.chain.n))
        ab[0, 1:] = self.minv_offdiagonal
        ab[1] = self.minv_diagonal
        return ab

    def minv_sparse(self) -> Any:
        """``M^-1`` as a :mod:`scipy.sparse` matrix (CSR)."""
        from scipy.sparse import diags

        o = self.minv_offdiagonal
        return diags([o, self.minv_diagonal, o], [-1, 0, 1], format="csr")

    def mass_matrix(self) -> NDArray[np.float64]:
        """The dense mass matrix ``M`` (only on request: O(n^2) memory).

        Raises
        ------
        TooLargeError
            If ``M`` would need more than :data:`pendula.core.units.MEMORY_LIMIT_BYTES`.
        """
        n = self.chain.n
        check_memory(8.0 * n * n, f"the dense {n}x{n} mass matrix")
        if self.is_rigid:
            return self.rigid.mass_matrix_phi()
        s = self.chain.hanging_masses
        ell = self.chain.lengths
        idx = np.arange(n)
        smax = s[np.maximum.outer(idx, idx)]
        return np.asarray(ell[:, None] * ell[None, :] * smax)

    def system_tridiagonal(
        self, equivalent: bool = False
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """``(lower, diag, upper)`` of ``A = M^-1 K`` (1/s^2), so that
        ``phi'' + A phi = (x'' / l_1) e_1`` for the undamped chain.

        With ``equivalent=True`` this is the paper's large-payload equivalent system:
        ``K ~ g m_t diag(l_i)`` and ``M^-1`` with the payload taken as infinite
        (``1 / (m_n + m_t) -> 0``); its forcing stays ``e_1 / l_1``.
        """
        c = self.chain
        self._point_mass("system_tridiagonal")
        if not equivalent:
            md, mo, k = self.minv_diagonal, self.minv_offdiagonal, self.stiffness
        else:
            if c.payload <= 0:
                from ..core.errors import ParameterError

                raise ParameterError(
                    "payload", "> 0 for the large-payload equivalent system", c.payload
                )
            m = c.masses
            inv = 1.0 / m
            inv[-1] = 0.0
            prev = np.concatenate(([0.0], inv[:-1]))
            md = (prev + inv) / c.lengths**2
            mo = -1.0 / (m[:-1] * c.lengths[:-1] * c.lengths[1:])
            k = c.g * c.payload * c.lengths
        return mo * k[:-1], md * k, mo * k[1:]

    # --------------------------------------------------------------- beaded string
    @_shared
    def bead_masses(self) -> NDArray[np.float64]:
        """Masses of the beaded string, kg (payload in the last)."""
        self._point_mass("bead_masses")
        return self.chain.point_masses

    @_shared
    def springs(self) -> NDArray[np.float64]:
        """Spring ``k_j = g S_j / l_j`` between bead ``j-1`` (the cart for ``j = 1``) and
        bead ``j``, N/m."""
        self._point_mass("springs")
        c = self.chain
        return c.g * c.hanging_masses / c.lengths

    @_shared
    def string_stiffness_diagonal(self) -> NDArray[np.float64]:
        """Diagonal of ``K_u``: ``k_i + k_{i+1}`` (``k_{n+1} = 0``), N/m."""
        k = self.springs
        return k + np.concatenate((k[1:], [0.0]))

    @_shared
    def string_stiffness_offdiagonal(self) -> NDArray[np.float64]:
        """Off-diagonal of ``K_u``: ``-k_{i+1}``, N/m."""
        return -self.springs[1:]

    @_shared
    def symmetric_tridiagonal(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(d, e)`` of ``m^-1/2 K_u m^-1/2`` whose eigenvalues are ``omega^2`` (rad^2/s^2)."""
        m = self.bead_masses
        sq = np.sqrt(m)
        d = self.string_stiffness_diagonal / m
        e = self.string_stiffness_offdiagonal / (sq[:-1] * sq[1:])
        return d, e

    @_shared
    def ldl_factors(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(D, D_j l_j^2)`` of ``L D L^T = B B^T``, where ``B = k^1/2 Delta m^-1/2`` is the
        bidiagonal factor of the string (``Delta`` the difference of neighbouring offsets):
        ``D_j = k_j / m_j``, ``D_j l_j^2 = k_j+1 / m_j``. ``B B^T`` has the eigenvalues of
        :attr:`symmetric_tridiagonal` (``B^T B``), and this form keeps the small ones to full
        relative accuracy (rad^2/s^2)."""
        k = self.springs
        m = self.bead_masses
        return k / m, k[1:] / m[:-1]

    def string_stiffness_dense(self) -> NDArray[np.float64]:
        """Dense ``K_u`` (for tests and small chains)."""
        n = self.chain.n
        check_memory(8.0 * n * n, f"the dense {n}x{n} string stiffness")
        o = self.string_stiffness_offdiagonal
        return np.diag(self.string_stiffness_diagonal) + np.diag(o, 1) + np.diag(o, -1)
