"""The chain's nonlinear equations in a local form, for harmonic balance (internal).

Unknowns per link ``i`` (1 = top): the angle ``phi_i``, the rod's tension beyond its static
value ``tau_i = T_i - g S_i`` and the absolute horizontal position ``X_i`` of mass ``i``
(``X_0 = x``, the cart). With ``d_i = (-sin phi_i, -cos phi_i)`` the rod's direction and
``n_i = (-cos phi_i, sin phi_i)`` its normal, mass ``i`` feels

``F_i = -T_i d_i + T_{i+1} d_{i+1} - m_i g e_y - cd_i X_i' e_x + P_i n_i - P_{i+1} n_{i+1}``

(``P_i = Q_i / l_i`` the joint dampers' torque on link ``i`` as a force pair, as in
:mod:`pendula.time._nonlinear_jit`; ``cd`` the drag). The rods are rigid:
``r_i'' - r_{i-1}'' = l_i (phi_i'' n_i - phi_i'^2 d_i)``, with ``r_i'' = F_i / m_i`` and
``r_0'' = x'' e_x``. Projected on ``n_i`` and ``d_i``, and with the kinematic relation
``X_i = X_{i-1} - l_i sin phi_i``, the three residuals of link ``i`` are

- ``Rn_i = (f_i - f_{i-1}) . n_i - l_i phi_i''``,
- ``Rd_i = (f_i - f_{i-1}) . d_i + l_i phi_i'^2``,
- ``RX_i = X_i'' - f_i^x`` for the harmonics ``k >= 1`` and
  ``X_i - X_{i-1} + l_i sin phi_i`` for the mean,

``f_i = F_i / m_i``. The horizontal motion of each mass comes from its own force balance
(not from the kinematic sum ``x - sum_j l_j sin phi_j``, which cancels to nothing for an
isolated payload): it is accurate relative to itself, however deep in the gap. Each
residual couples link ``i`` to its neighbours only (to the second neighbours through the
joint dampers' rates): the harmonic-balance Jacobian is block-banded.
The static part is removed exactly (``g S_i (cos phi_i - 1) = -2 g S_i sin^2(phi_i / 2)``),
so that nothing of size ``g S_i`` cancels at small amplitude. Every operation is analytic:
the same code runs on complex arrays for the complex-step derivatives.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["ChainParameters", "time_residual", "VARIABLES"]

Array = NDArray[np.float64]

#: The time-domain inputs of :func:`time_residual`, in order.
VARIABLES = ("phi", "dphi", "ddphi", "tau", "V")


@dataclass(frozen=True)
class ChainParameters:
    """The chain's numbers the residual needs (point masses, payload in the last)."""

    l: Array  # noqa: E741 - the physics' symbol
    m: Array
    S: Array
    g: float
    joints: Array
    drag: Array

    @property
    def n(self) -> int:
        return int(self.l.size)

    @property
    def has_joints(self) -> bool:
        return bool(np.any(self.joints))


def _up(a: Any) -> Any:
    """``a[k + 1]`` with zero below the last link."""
    out = np.zeros_like(a)
    out[:-1] = a[1:]
    return out


def _down(a: Any, top: Any) -> Any:
    """``a[k - 1]`` with ``top`` above the first link."""
    out = np.empty_like(a)
    out[1:] = a[:-1]
    out[0] = top
    return out


def time_residual(
    p: ChainParameters, phi: Any, dphi: Any, ddphi: Any, tau: Any, V: Any, xdd: Any,
    kappa: Any = 0.0,
) -> tuple[Any, Any, Any, Any]:  # fmt: skip
    """``(Rn, Rd, l sin phi, f^x)`` at every sample, arrays (n, M) (``f^x`` the horizontal
    acceleration of each mass, force over mass), from the time samples of the
    angles and their rates, the tensions' dynamic parts ``tau``, the masses' horizontal
    velocities ``V`` and the cart's acceleration ``xdd`` (M,). ``kappa`` adds a drag
    ``kappa m_i`` on every mass (the unfolding parameter of free oscillations)."""
    lc = p.l[:, None]
    s = np.sin(phi)
    c = np.cos(phi)
    gS = (p.g * p.S)[:, None]
    T = gS + tau
    fx = T * s
    fx = fx - _up(fx)
    cm = 2.0 * gS * np.sin(0.5 * phi) ** 2  # g S (1 - cos phi), no cancellation
    fy = tau * c - cm
    fy = fy - _up(fy)
    if p.has_joints:
        cj = p.joints[:, None]
        rel = dphi - _down(dphi, 0.0)  # phi_k' - phi_{k-1}'; the cart does not turn
        tq = cj * rel
        P = (_up(tq) - tq) / lc
        fx = fx - (P * c - _up(P * c))
        fy = fy + (P * s - _up(P * s))
    drag = p.drag[:, None] + kappa * p.m[:, None]
    if np.any(drag != 0):
        fx = fx - drag * V
    fx = fx / p.m[:, None]
    fy = fy / p.m[:, None]
    dx = fx - _down(fx, xdd)
    dy = fy - _down(fy, np.zeros_like(xdd))
    Rn = -dx * c + dy * s - lc * ddphi
    Rd = -dx * s - dy * c + lc * dphi * dphi
    return Rn, Rd, lc * s, fx
