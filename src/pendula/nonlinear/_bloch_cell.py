"""One cell of the infinite periodic chain under a uniform tension (internal).

The model (docs/nonlinear.md, "Nonlinear Bloch waves"): beads ``m_i`` on rigid massless
rods ``l_i`` repeating with the cell, every rod under the same static tension ``T0`` (the
paper's large-payload lattice made exact), the beads' weight neglected against it; finite
angles and the rods' dynamic tensions kept. Rod ``i`` hangs bead ``i`` from bead ``i - 1``
(rod 1 from the previous cell's last bead).

Convention: a Bloch wave of wavenumber ``k`` per cell has cell ``c + 1`` moving as cell
``c`` delayed by ``k / omega``; the complex amplitude of harmonic ``h`` in cell ``c`` carries
``exp(-i h c k)``.

This module has the cell's linear Bloch problem and the weakly nonlinear (Lindstedt-Poincare)
frequency shift; :mod:`pendula.nonlinear.bloch` has the harmonic balance.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core import validate as v
from ..core.errors import ParameterError

__all__ = ["Cell", "cell_of", "linear_bloch", "frequency_shift"]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]


@dataclass(frozen=True)
class Cell:
    """Masses (kg), lengths (m) of one cell and the uniform static tension ``T0`` (N)."""

    m: Array
    l: Array  # noqa: E741 - the physics' symbol
    T0: float
    omega0: float  # the chain's reference frequency, rad/s (the Omega unit)

    @property
    def n(self) -> int:
        return int(self.m.size)


def cell_of(chain: Any, tension: Any = None) -> Cell:
    """The repeating cell of a point-mass ``chain`` (its smallest period) and the tension:
    ``tension`` in N, default the large-payload value ``g m_payload``."""
    from ..lattice.equivalent import detect_period
    from ..model.chain import Chain

    if not isinstance(chain, Chain):
        raise ParameterError("chain", "a pendula Chain", type(chain).__name__)
    if chain.is_rigid:
        raise ParameterError("chain", "a point-mass chain (no rigid-body links) for Bloch waves")
    p = detect_period(chain.masses, chain.lengths)
    if p == chain.n and chain.n > 1:
        raise ParameterError(
            "chain", "a chain whose masses and lengths repeat (at least two cells)",
            detail=f"its {chain.n} links have no repeating pattern",
        )  # fmt: skip
    if tension is None:
        if chain.payload <= 0:
            raise ParameterError("tension", "a positive tension in N (the chain has no payload)")
        T0 = float(chain.g * chain.payload)
    else:
        T0 = v.positive_scalar("tension", tension)
    m = np.asarray(chain.masses[:p], dtype=float)
    length = np.asarray(chain.lengths[:p], dtype=float)
    return Cell(m=m, l=length, T0=T0, omega0=float(chain.omega0))


def check_wavenumbers(k: Any) -> Array:
    """Wavenumbers per cell in (0, pi), rad (0 and pi are excluded: see
    :func:`frequency_shift`)."""
    kk = np.atleast_1d(v.finite_array("wavenumbers", k)).astype(float)
    if kk.size == 0 or np.any(kk <= 0) or np.any(kk >= np.pi):
        raise ParameterError("wavenumbers", "values in (0, pi) rad per cell (0 and pi excluded)")
    return kk


def _stiffness(cell: Cell, k: float) -> CArray:
    """The Hermitian Bloch stiffness ``K(k)`` of the beads' horizontal motion, N/m."""
    n, T0 = cell.n, cell.T0
    s = T0 / cell.l  # rod i's spring T0 / l_i
    s_below = np.roll(s, -1)  # rod i + 1 (rod 1 of the next cell below bead n)
    K = np.diag(s + s_below).astype(complex)
    for i in range(1, n):
        K[i, i - 1] -= s[i]
        K[i - 1, i] -= s[i]
    # rod 1 joins bead n of the previous cell (U_0 = U_n e^{ik}) to bead 1
    K[0, n - 1] -= s[0] * np.exp(1j * k)
    K[n - 1, 0] -= s[0] * np.exp(-1j * k)
    return K


def linear_bloch(cell: Cell, k: float, branch: int) -> tuple[float, CArray]:
    """``(omega_0, U)``: the linear Bloch frequency (rad/s) of ``branch`` (1 = lowest) and
    the beads' complex horizontal amplitudes in the cell, m (unit mass-norm)."""
    import scipy.linalg as sla

    K = _stiffness(cell, k)
    w2, vec = sla.eigh(K, np.diag(cell.m).astype(complex))
    j = branch - 1
    return float(np.sqrt(max(w2[j], 0.0))), vec[:, j]


def slopes(cell: Cell, k: float, U: CArray) -> CArray:
    """``sigma_i = (U_{i-1} - U_i) / l_i``: the complex amplitudes of the rods' angles at
    first order (``U_0 = U_n e^{ik}``)."""
    above = np.concatenate(([U[-1] * np.exp(1j * k)], U[:-1]))
    return (above - U) / cell.l


def frequency_shift(cell: Cell, k: float, branch: int, reference: int | None = None
                    ) -> tuple[float, float, int]:  # fmt: skip
    """``(omega_0, c, ref)``: the Lindstedt-Poincare coefficient ``c`` (rad/s per rad^2) of
    ``omega = omega_0 + c A^2 + O(A^4)``, ``A`` the amplitude of rod ``ref``'s angle
    (0-based; default the rod with the largest angle).

    Second order: the rods' shortening ``l_i (1 - cos phi_i)`` drives the beads' vertical
    accelerations at ``2 omega`` (Bloch wavenumber ``2k``) and, with them, the tensions;
    the mean tension rises so that the mean vertical pull stays ``T0``. Third order: the
    tensions' swing times the angles feeds back on the horizontal motion; its projection on
    the linear mode is the shift (docs/nonlinear.md has the derivation). At ``2k = 0 mod
    2 pi`` (k = 0, pi) the vertical problem is singular: ``c`` grows as ``(pi - k)^-2``.
    """
    w0, U = linear_bloch(cell, k, branch)
    sig = slopes(cell, k, U)
    ref = int(np.argmax(np.abs(sig))) if reference is None else reference
    scale = 1.0 / abs(sig[ref])
    U = U * scale
    sig = sig * scale
    m, length, T0 = cell.m, cell.l, cell.T0
    # harmonic 2 of the vertical accelerations: W_i - W_{i-1} = -w0^2 l_i sig_i^2, W_0 = W_n e^{2ik}
    e2 = np.exp(2j * k)
    jumps = -(w0**2) * length * sig**2
    Wn = np.sum(jumps) / (1.0 - e2)
    W = Wn * e2 + np.cumsum(jumps)
    # m_i W_i = p_i - p_{i+1}, p_{n+1} = p_1 e^{-2ik}: the rods' vertical pull beyond T0
    p1 = np.sum(m * W) / (1.0 - np.conj(e2))
    p = p1 - np.concatenate(([0.0], np.cumsum(m * W)[:-1]))
    t2 = p + 0.25 * T0 * sig**2  # tension's 2nd harmonic (tau = P + T0 sin^2 phi / 2)
    t0 = 0.25 * T0 * np.abs(sig) ** 2  # its mean (the mean pull T cos phi stays T0)
    num = np.sum(length * (t0 * np.abs(sig) ** 2 + 0.5 * t2 * np.conj(sig) ** 2))
    den = 2.0 * w0 * float(np.sum(m * np.abs(U) ** 2))
    return w0, float(num.real / den), ref
