"""The chain's nonlinear equations in a local form, for harmonic balance (internal): their
derivation and the chain's numbers; :mod:`pendula.nonlinear._residual_jit` evaluates them.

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
the same kernel runs on complex arrays for the complex-step derivatives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

__all__ = ["ChainParameters"]

Array = NDArray[np.float64]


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
