"""Rigid-body parameters of a chain's links and bobs, and the reference (dense) forms of the
rigid-body mass matrix used to check the O(n) kernels.

Link ``k`` (length ``l_k``, from joint ``k`` down to joint ``k + 1``) has mass ``r_k``, its
centre of mass ``c_k l_k`` below joint ``k`` and moment of inertia ``J_k`` about that centre
(about axes across the link; a thin link has none about its own axis); bob ``k`` (mass
``m_k``, the payload added to the last) sits at the lower end with inertia ``B_k`` about
its centre (a sphere) and turns with the link. Each link and its bob are one rigid body of
mass ``mu_k = r_k + m_k``, centre of mass ``s_k = (r_k c_k + m_k) l_k / mu_k`` below the
joint and transverse inertia about the joint ``I_k = J_k + B_k + r_k c_k^2 l_k^2 + m_k l_k^2``.

The names are those of :class:`pendula.Chain`'s rigid-body fields (``link_masses``,
``link_centers``, ``link_inertias``, ``bob_inertias``); :meth:`RigidBodies.from_chain`
reads them when the chain has them, the defaults (point masses) otherwise.

Examples
--------
>>> from pendula import Chain
>>> from pendula.time.bodies import RigidBodies
>>> b = RigidBodies.of(2, link_masses=0.1, bob_inertias=1e-4)
>>> b.is_point_mass, b.link_centers.tolist()
(False, [0.5, 0.5])
>>> RigidBodies.from_chain(Chain.uniform(3)).is_point_mass
True
>>> RigidBodies.of(2, link_masses=[0.1, 0.1]) == b.__class__.of(2, link_masses=0.1)
True
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.errors import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = [
    "RigidBodies",
    "body_constants",
    "gravity_stiffness",
    "planar_mass_matrix",
    "spherical_mass_matrix",
]

Array = NDArray[np.float64]

_FIELDS = ("link_masses", "link_centers", "link_inertias", "bob_inertias")
_DEFAULTS = {"link_masses": 0.0, "link_centers": 0.5, "link_inertias": 0.0, "bob_inertias": 0.0}

#: Largest chain for which the dense reference mass matrices are formed.
DENSE_LIMIT = 2000


def _field(name: str, value: Any, n: int) -> Array:
    if value is None:
        value = _DEFAULTS[name]
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, f"a number or {n} numbers", value) from None
    if a.ndim > 1 or (a.ndim == 1 and a.size not in (1, n)):
        raise ParameterError(name, f"a number or {n} numbers (one per link)", value)
    out = np.broadcast_to(a.reshape(-1) if a.ndim else a, (n,)).astype(float)
    if not np.isfinite(out).all():
        raise ParameterError(name, "finite numbers", value)
    if name == "link_centers":
        if np.any(out < 0) or np.any(out > 1):
            raise ParameterError(name, "fractions of the link's length in [0, 1]", value)
    elif np.any(out < 0):
        raise ParameterError(name, "numbers >= 0", value)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class RigidBodies:
    """Link masses (kg), link centres of mass (fractions of the length from the upper
    joint), link inertias about their centres and bob inertias (kg m^2), one per link."""

    link_masses: Array
    link_centers: Array
    link_inertias: Array
    bob_inertias: Array

    @classmethod
    def of(
        cls,
        n: int,
        link_masses: ArrayLike | None = None,
        link_centers: ArrayLike | None = None,
        link_inertias: ArrayLike | None = None,
        bob_inertias: ArrayLike | None = None,
    ) -> RigidBodies:
        """From explicit values (a number is broadcast to every link; ``None``: default)."""
        n = v.positive_int("n", n)
        vals = (link_masses, link_centers, link_inertias, bob_inertias)
        arrays = [_field(name, val, n) for name, val in zip(_FIELDS, vals, strict=True)]
        return cls(*arrays)

    @classmethod
    def from_chain(cls, chain: Chain) -> RigidBodies:
        """The chain's rigid-body fields when it has them, else point masses."""
        return cls.of(chain.n, *(getattr(chain, name, None) for name in _FIELDS))

    @property
    def n(self) -> int:
        return int(self.link_masses.size)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, RigidBodies):
            return NotImplemented
        return all(np.array_equal(getattr(self, f), getattr(other, f)) for f in _FIELDS)

    def __hash__(self) -> int:
        return hash(tuple(getattr(self, f).tobytes() for f in _FIELDS))

    @property
    def is_point_mass(self) -> bool:
        """No link mass, link inertia or bob inertia (the centres then do not matter)."""
        return not (np.any(self.link_masses) or np.any(self.link_inertias)) and not np.any(
            self.bob_inertias
        )


def body_constants(
    bodies: RigidBodies, bob_masses: Array, lengths: Array
) -> tuple[Array, Array, Array]:
    """``(mu, mu s, I)`` per body: mass, first moment about the joint (kg m) and transverse
    inertia about the joint (kg m^2); ``bob_masses`` include the payload."""
    r, c, ell = bodies.link_masses, bodies.link_centers, lengths
    mu = r + bob_masses
    ms = (r * c + bob_masses) * ell
    inertia = bodies.link_inertias + bodies.bob_inertias + (r * c * c + bob_masses) * ell * ell
    return mu, ms, inertia


def _coefficients(mu: Array, ms: Array, inertia: Array, ell: Array) -> tuple[Array, Array]:
    """``h_k = mu_k s_k + l_k sum_{i>k} mu_i`` and ``I_k + l_k^2 sum_{i>k} mu_i`` (diagonal)."""
    below = np.concatenate((np.cumsum(mu[::-1])[::-1][1:], [0.0]))
    return ms + ell * below, inertia + ell * ell * below


def _check_size(n: int) -> None:
    if n > DENSE_LIMIT:
        raise ParameterError("n", f"<= {DENSE_LIMIT} for a dense reference matrix", n)


def planar_mass_matrix(
    bodies: RigidBodies, bob_masses: Array, lengths: Array, phi: ArrayLike
) -> Array:
    """Dense mass matrix of the planar chain in the absolute angles at ``phi`` (a reference
    for checks at small ``n``; the simulations never form it):
    ``M_jk = cos(phi_j - phi_k) l_min(j,k) h_max(j,k)`` off the diagonal."""
    ell = np.asarray(lengths, dtype=float)
    _check_size(ell.size)
    mu, ms, inertia = body_constants(bodies, np.asarray(bob_masses, dtype=float), ell)
    h, diag = _coefficients(mu, ms, inertia, ell)
    idx = np.arange(ell.size)
    lo = np.minimum.outer(idx, idx)
    hi = np.maximum.outer(idx, idx)
    p = np.asarray(phi, dtype=float)
    m = ell[lo] * h[hi] * np.cos(p[:, None] - p[None, :])
    m[idx, idx] = diag
    return np.asarray(m)


def _tangents(alpha: Array, beta: Array) -> Array:
    """``(n, 3, 2)``: the columns ``de/dalpha``, ``de/dbeta`` of each link's direction."""
    sa, ca, sb, cb = np.sin(alpha), np.cos(alpha), np.sin(beta), np.cos(beta)
    t = np.empty((alpha.size, 3, 2))
    t[:, :, 0] = np.stack((-ca * cb, 0 * ca, sa * cb), axis=1)
    t[:, :, 1] = np.stack((sa * sb, -cb, ca * sb), axis=1)
    return t


def spherical_mass_matrix(
    bodies: RigidBodies, bob_masses: Array, lengths: Array, alpha: ArrayLike, beta: ArrayLike
) -> Array:
    """Dense ``(2n, 2n)`` mass matrix of the spherical chain in the angles ordered
    ``(alpha_1, beta_1, alpha_2, ...)`` (reference for checks at small ``n``): blocks
    ``l_min h_max E_j^T E_k`` with ``E_k = de_k/d(alpha_k, beta_k)``."""
    ell = np.asarray(lengths, dtype=float)
    n = ell.size
    _check_size(n)
    mu, ms, inertia = body_constants(bodies, np.asarray(bob_masses, dtype=float), ell)
    h, diag = _coefficients(mu, ms, inertia, ell)
    t = _tangents(np.asarray(alpha, dtype=float), np.asarray(beta, dtype=float))
    idx = np.arange(n)
    coef = ell[np.minimum.outer(idx, idx)] * h[np.maximum.outer(idx, idx)]
    coef[idx, idx] = diag
    blocks = np.einsum("jak,ial->jkil", t, t)  # E_j^T E_i, (n, 2, n, 2)
    return np.asarray((blocks * coef[:, None, :, None]).reshape(2 * n, 2 * n))


def gravity_stiffness(bodies: RigidBodies, bob_masses: Array, lengths: Array, g: float) -> Array:
    """Diagonal of the gravity stiffness at the hanging position (per angle):
    ``g (mu_k s_k + l_k sum_{i>k} mu_i) = g h_k``."""
    ell = np.asarray(lengths, dtype=float)
    mu, ms, inertia = body_constants(bodies, np.asarray(bob_masses, dtype=float), ell)
    h, _ = _coefficients(mu, ms, inertia, ell)
    return np.asarray(g * h)
