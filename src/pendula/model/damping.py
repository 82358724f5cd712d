"""Damping models: joint dampers, air drag, Rayleigh damping and modal damping.

They act on the linear model ``M phi'' + C phi' + K phi = f x''`` (plus, for drag, a forcing
by the cart's velocity):

``joints``
    viscous rotational dampers at the joints, N m s/rad. Joint 1 is between the cart (which
    does not rotate) and link 1, joint ``i`` between links ``i-1`` and ``i``; the
    dissipation is ``R = 1/2 sum_i c_i (phi_i' - phi_{i-1}')^2``, so ``C`` is tridiagonal.
``drag``
    viscous dampers from each mass to the fixed ground (air drag, linearised), N s/m per
    mass: ``m_i X_i'' = ... - c_i X_i'`` on the mass's *absolute* horizontal velocity
    ``X_i' = x' - u_i'``. In the offsets ``u`` it is the diagonal ``diag(c)`` and a forcing
    ``c_i x'`` by the cart's velocity.
``alpha``, ``beta``
    Rayleigh damping ``C = alpha M + beta K`` (alpha in 1/s, beta in s).
``zeta``
    a modal damping ratio applied to every mode (exact modal superposition).

The undamped model (``Damping()``, or ``None`` wherever a damping is accepted) stays exact:
its poles lie on the imaginary axis.

Which models keep the band gap
------------------------------
The gap is a property of a *local* chain (each mass talks only to its neighbours); a
damping model keeps it only if it is local too.

- local: ``joints`` (relative rates of neighbouring links), ``beta`` (``beta K`` = a damper
  beside each spring) and ``drag`` (dampers to the fixed ground on the absolute velocity);
- bypass the gap: ``zeta`` (modal damping couples every mass to every other) and ``alpha``
  (``alpha M`` in the angle coordinates = a damper ``alpha m_i`` from every mass to the
  *cart*, which drives each mass directly).

Payload-to-cart acceleration inside the gap (exact FRF, ``pendula.frequency_response``;
joints ``c = 2 zeta m_1 l_1^2 w_c``, drag ``c_i = 2 zeta m_i w_c``, i.e. the dissipation of a
modal ``zeta = 0.02`` at the gap centre ``w_c``; the payload's drag includes its mass):

=========================  ===============================  ==========================
model                      case II (n = 15, mu = 0.25,      crane (examples/crane.toml)
                           rho = 1e3), Omega = 2.0          at 15 Hz
=========================  ===============================  ==========================
undamped                   -149.8 dB                        -112.2 dB
joints                     -136.0 dB                        -98.6 dB
drag                       -149.9 dB                        -112.3 dB
modal 0.02                 -76.1 dB                         -63.6 dB
rayleigh alpha = 0.5       -52.0 dB                         -45.5 dB
=========================  ===============================  ==========================

Every analysis in :mod:`pendula.frequency` (frequency responses, steady-state fields, poles
and zeros, the state-space export) supports every model here, drag included.

Examples
--------
>>> from pendula import Chain, Damping
>>> d = Damping.rayleigh(beta=1e-3)
>>> d.is_tridiagonal, d.is_zero
(True, False)
>>> Damping.joint(0.1).phi_damping_matrix(Chain.uniform(2)).tolist()
[[0.2, -0.1], [-0.1, 0.1]]
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.errors import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from .chain import Chain

__all__ = ["Damping", "as_damping"]


def _numbers(name: str, value: Any, allowed: str) -> NDArray[np.float64]:
    """``value`` as a float array (text, booleans, complex refused with ``allowed``)."""
    try:
        return v.finite_array(name, value)
    except ParameterError:
        raise ParameterError(name, allowed, value) from None


@dataclass(frozen=True)
class Damping:
    """A damping model (immutable). Combine joint and Rayleigh terms freely; modal damping
    stands alone."""

    joints: NDArray[np.float64] | float = 0.0
    drag: NDArray[np.float64] | float = 0.0
    alpha: float = 0.0
    beta: float = 0.0
    zeta: float = 0.0
    _joint_array: NDArray[np.float64] | None = field(default=None, repr=False, compare=False)
    _drag_array: NDArray[np.float64] | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "alpha", v.nonnegative_scalar("alpha", self.alpha))
        object.__setattr__(self, "beta", v.nonnegative_scalar("beta", self.beta))
        object.__setattr__(self, "zeta", v.nonnegative_scalar("zeta", self.zeta))
        if self.zeta >= 1:
            raise ParameterError("zeta", "in [0, 1) (underdamped modes)", self.zeta)
        j = np.atleast_1d(_numbers("joints", self.joints, "finite and >= 0 (N m s/rad)"))
        if not np.isfinite(j).all() or (j < 0).any():
            raise ParameterError("joints", "finite and >= 0 (N m s/rad)", self.joints)
        object.__setattr__(self, "_joint_array", j)
        c = np.atleast_1d(_numbers("drag", self.drag, "finite and >= 0 (N s/m per mass)"))
        if c.ndim != 1 or not np.isfinite(c).all() or (c < 0).any():
            raise ParameterError("drag", "finite and >= 0 (N s/m per mass)", self.drag)
        object.__setattr__(self, "_drag_array", c)
        if self.zeta > 0 and (self.alpha or self.beta or (j > 0).any() or (c > 0).any()):
            raise ParameterError(
                "zeta", "used alone (not with joints, drag, alpha or beta)", self.zeta
            )

    # ---------------------------------------------------------------- constructors
    @classmethod
    def none(cls) -> Damping:
        """No damping."""
        return cls()

    @classmethod
    def joint(cls, c: ArrayLike) -> Damping:
        """Rotational dampers of ``c`` N m s/rad at every joint (or one value per joint)."""
        return cls(joints=np.asarray(c, dtype=float))

    @classmethod
    def air_drag(cls, c: ArrayLike) -> Damping:
        """Viscous drag of ``c`` N s/m on every mass's absolute horizontal velocity (or one
        value per mass, from the top; the last includes the payload)."""
        return cls(drag=np.asarray(c, dtype=float))

    @classmethod
    def rayleigh(cls, alpha: float = 0.0, beta: float = 0.0) -> Damping:
        """Rayleigh damping ``C = alpha M + beta K``."""
        return cls(alpha=alpha, beta=beta)

    @classmethod
    def modal(cls, zeta: float) -> Damping:
        """The same damping ratio ``zeta`` in every mode."""
        return cls(zeta=zeta)

    # ---------------------------------------------------------------- properties
    @property
    def joint_values(self) -> NDArray[np.float64]:
        assert self._joint_array is not None
        return self._joint_array

    @property
    def drag_values(self) -> NDArray[np.float64]:
        assert self._drag_array is not None
        return self._drag_array

    @property
    def is_zero(self) -> bool:
        return not (self.alpha or self.beta or self.zeta or self.has_joints or self.has_drag)

    @property
    def has_joints(self) -> bool:
        return bool((self.joint_values > 0).any())

    @property
    def has_drag(self) -> bool:
        return bool((self.drag_values > 0).any())

    @property
    def is_tridiagonal(self) -> bool:
        """True when ``M^-1 C`` is tridiagonal (no joint dampers, drag or modal damping)."""
        return not self.has_joints and not self.has_drag and self.zeta == 0

    def drag_coefficients(self, n: int) -> NDArray[np.float64]:
        """Drag coefficient of each of the ``n`` masses, N s/m."""
        c = self.drag_values
        if c.size == 1:
            return np.full(n, float(c[0]))
        if c.size != n:
            raise ParameterError("drag", f"a scalar or {n} values (one per mass)", c.size)
        return c

    def joint_coefficients(self, n: int) -> NDArray[np.float64]:
        """Damper coefficient at each of the ``n`` joints."""
        j = self.joint_values
        if j.size == 1:
            return np.full(n, float(j[0]))
        if j.size != n:
            raise ParameterError("joints", f"a scalar or {n} values (one per joint)", j.size)
        return j

    def phi_damping_tridiagonal(
        self, chain: Chain
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Diagonal and off-diagonal of the joint-damper matrix ``C_phi`` (N m s)."""
        c = self.joint_coefficients(chain.n)
        nxt = np.concatenate((c[1:], [0.0]))
        return c + nxt, -c[1:]

    def phi_damping_matrix(self, chain: Chain) -> NDArray[np.float64]:
        """Dense ``C`` in the angle coordinates (small chains, tests, export).

        Drag also forces the chain through the cart's velocity (``L^T c x'`` in these
        coordinates), which this matrix does not hold."""
        lin = chain.linear()
        d, o = self.phi_damping_tridiagonal(chain)
        C = np.diag(d) + np.diag(o, 1) + np.diag(o, -1)
        if self.alpha:
            C = C + self.alpha * lin.mass_matrix()
        if self.beta:
            C = C + self.beta * np.diag(lin.stiffness)
        if self.has_drag:
            L = np.tril(np.broadcast_to(chain.lengths, (chain.n, chain.n)))  # u = L phi
            C = C + L.T @ (self.drag_coefficients(chain.n)[:, None] * L)
        if self.zeta:
            C = C + _modal_phi_damping(chain, self.zeta)
        return C


def _modal_phi_damping(chain: Chain, zeta: float) -> NDArray[np.float64]:
    m = chain.modes(shapes=True)
    M = chain.linear().mass_matrix()
    assert m.angles is not None
    P = m.angles.T  # mass-normalised: P^T M P = I
    MP = M @ P
    return np.asarray(MP @ np.diag(2 * zeta * m.omega) @ MP.T)


def as_damping(damping: Any) -> Damping:
    """Accept ``None``, a :class:`Damping`, or a dict of its fields."""
    if damping is None:
        return Damping()
    if isinstance(damping, Damping):
        return damping
    if isinstance(damping, dict):
        try:
            return Damping(**damping)
        except TypeError:
            raise ParameterError(
                "damping", "a Damping or a dict with keys joints, drag, alpha, beta, zeta", damping
            ) from None
    raise ParameterError("damping", "None, a Damping or a dict", damping)
