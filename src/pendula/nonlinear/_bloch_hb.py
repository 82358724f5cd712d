"""Harmonic balance of one cell with Bloch boundary conditions (internal).

Unknowns per rod ``i`` of the cell: the angle ``phi_i`` and the dynamic tension
``tau_i = T_i - T0`` (scaled by ``T0``), each ``2H + 1`` real Fourier coefficients, and the
frequency ``omega``. The equations are those of :mod:`pendula.nonlinear._residual` (the
rods' rigidity projected on their normal and direction, ``Rn`` and ``Rd``) with the
neighbours' unknowns taken from the cell itself: the previous cell's last rod is this
cell's last rod advanced by ``k / omega`` (harmonic ``h`` rotated by ``+h k``), the next
cell's first rod this cell's first rod delayed by as much. The horizontal positions are not
unknowns: only the beads' accelerations enter, and they are forces over masses.

Four conditions close the autonomous problem: the phase (``sin theta`` coefficient of the
reference angle zero), the amplitude (its ``cos theta`` coefficient), the mean vertical pull
``<T_1 cos phi_1> = T0`` (the tension's level, which the cell's equations leave free) and
no mean drift per cell ``<sum l_i sin phi_i> = 0`` (the equations are invariant under a
rotation of every rod). The system has one more row than unknowns beyond the symmetries it
removes; Gauss-Newton with a least-squares step solves it (consistent equations: quadratic
convergence), dense, in a cell's few hundred unknowns.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ._bloch_cell import Cell
from ._fourier import FourierBasis
from .newton import NoConvergence

__all__ = ["BlochSystem"]

Array = NDArray[np.float64]

_H = 1e-30  # complex step


def rotation(harmonics: int, angle: float) -> Array:
    """The matrix taking the coefficients of ``q(theta)`` to those of ``q(theta + angle)``."""
    N = 2 * harmonics + 1
    R = np.zeros((N, N))
    R[0, 0] = 1.0
    for h in range(1, harmonics + 1):
        c, s = np.cos(h * angle), np.sin(h * angle)
        a, b = 2 * h - 1, 2 * h
        R[a, a], R[a, b] = c, s  # a' = a cos + b sin
        R[b, a], R[b, b] = -s, c  # b' = b cos - a sin
    return R


class BlochSystem:
    """The scaled residual of one cell's Bloch wave of wavenumber ``k``."""

    def __init__(self, cell: Cell, k: float, harmonics: int, samples: int | None = None):
        self.cell = cell
        self.k = float(k)
        self.basis = FourierBasis.make(harmonics, samples)
        self.prev = rotation(harmonics, self.k)  # the cell above: advanced
        self.next = rotation(harmonics, -self.k)  # the cell below: delayed
        m = cell.m
        m_above = np.roll(m, 1)  # bead i - 1 (bead n of the cell above for rod 1)
        self.row_scale = 1.0 / (cell.T0 * (1.0 / m + 1.0 / m_above))
        self.l_ref = float(np.mean(cell.l))

    @property
    def N(self) -> int:  # noqa: N802 - the harmonic-balance symbol
        return self.basis.size

    @property
    def size(self) -> int:
        return 2 * self.cell.n * self.N

    def split(self, z: Any) -> tuple[Any, Any]:
        """``(phi, tau)`` coefficients (..., n, N), ``tau`` in N."""
        Z = z.reshape(z.shape[:-1] + (self.cell.n, 2, self.N))
        return Z[..., 0, :], Z[..., 1, :] * self.cell.T0

    def join(self, phi: Array, tau: Array) -> Array:
        return np.stack((phi, tau / self.cell.T0), axis=-2).reshape(-1)

    def residual(self, z: Any, omega: Any, amplitude: float, reference: int) -> Any:
        """Scaled equations (..., size + 4); ``z`` (..., size), ``omega`` (...) broadcast."""
        b, c = self.basis, self.cell
        T0 = c.T0
        phi, tau = self.split(z)
        # the rods beside the cell: the last rod of the cell above, the first of the cell below
        phi_e = np.concatenate(
            (phi[..., -1:, :] @ self.prev.T, phi, phi[..., :1, :] @ self.next.T), axis=-2
        )
        tau_e = np.concatenate(
            (tau[..., -1:, :] @ self.prev.T, tau, tau[..., :1, :] @ self.next.T), axis=-2
        )
        w = np.asarray(omega)[..., None, None]
        D = b.D
        dphi_c = (phi @ D.T) * w
        ddphi_c = (dphi_c @ D.T) * w
        ph = phi_e @ b.E.T
        ta = tau_e @ b.E.T
        s, co = np.sin(ph), np.cos(ph)
        cm = 2.0 * T0 * np.sin(0.5 * ph) ** 2  # T0 (1 - cos phi), no cancellation
        hx = (T0 + ta) * s  # each rod's pull on the bead below it, horizontal ...
        hy = ta * co - cm  # ... and vertical beyond T0
        m_e = np.concatenate((c.m[-1:], c.m))[:, None]  # beads 0 (the cell above's n) .. n
        fx = (hx[..., :-1, :] - hx[..., 1:, :]) / m_e
        fy = (hy[..., :-1, :] - hy[..., 1:, :]) / m_e
        dx = fx[..., 1:, :] - fx[..., :-1, :]
        dy = fy[..., 1:, :] - fy[..., :-1, :]
        si, ci = s[..., 1:-1, :], co[..., 1:-1, :]
        lc = c.l[:, None]
        dphi_t = dphi_c @ b.E.T
        Rn = -dx * ci + dy * si - lc * (ddphi_c @ b.E.T)
        Rd = -dx * si - dy * ci + lc * dphi_t * dphi_t
        rs = self.row_scale[:, None]
        R = np.stack(((Rn @ b.E_plus.T) * rs, (Rd @ b.E_plus.T) * rs), axis=-2)
        R = R.reshape(R.shape[:-3] + (self.size,))
        pull = np.mean(hy[..., 1, :], axis=-1) / T0  # <T_1 cos phi_1> - T0
        drift = np.mean(np.sum(lc * si, axis=-2), axis=-1) / self.l_ref
        phase = phi[..., reference, 2]
        amp = phi[..., reference, 1] - amplitude
        extra = np.stack((phase, amp, pull, drift), axis=-1)
        return np.concatenate((R, extra), axis=-1)

    def jacobian(self, z: Array, omega: float, amplitude: float, reference: int) -> Array:
        """Dense ``d(residual) / d(z, omega)`` by complex steps, all columns at once."""
        nz = z.size
        Z = np.tile(z.astype(complex), (nz + 1, 1))
        Z[np.arange(nz), np.arange(nz)] += 1j * _H
        W = np.full(nz + 1, omega, dtype=complex)
        W[-1] += 1j * _H * max(abs(omega), 1.0)
        J = self.residual(Z, W, amplitude, reference).imag / _H
        J[-1] /= max(abs(omega), 1.0)
        return np.asarray(J.T)

    def solve(self, z: Array, omega: float, amplitude: float, reference: int,
              tol: float = 1e-12, max_iter: int = 30) -> tuple[Array, float]:  # fmt: skip
        """Gauss-Newton from ``(z, omega)``."""
        prev = np.inf
        for _ in range(max_iter):
            R = self.residual(z, omega, amplitude, reference)
            J = self.jacobian(z, omega, amplitude, reference)
            step = np.linalg.lstsq(J, -R, rcond=None)[0]
            if not np.all(np.isfinite(step)):
                raise NoConvergence("not finite")
            z = z + step[:-1]
            omega = omega + float(step[-1])
            rel = max(float(np.max(np.abs(step[:-1]))) / max(float(np.max(np.abs(z))), 1e-300),
                      abs(float(step[-1])) / abs(omega))  # fmt: skip
            if rel <= tol or (rel <= 1e-9 and rel > 0.5 * prev):
                return z, omega
            # near the zone's end the uniform swing of the tension is nearly free (its
            # singular value falls as (pi - k)^2): the step's rounding floor rises above
            # 1e-9 while the equations are met to rounding
            if rel <= 1e-6 and rel > 0.5 * prev:
                if np.max(np.abs(self.residual(z, omega, amplitude, reference))) < 1e-13:
                    return z, omega
            if rel > prev and rel > 1e-6 and np.isfinite(prev):
                raise NoConvergence("diverging")
            prev = rel
        raise NoConvergence("no convergence")

    def linear_guess(self, U: Any, sigma: Any, reference: int, amplitude: float) -> Array:
        """The first-order wave: angles ``Re(sigma_i e^{i theta})`` scaled to the amplitude,
        with the reference angle's phase zero; tensions zero."""
        sig = np.asarray(sigma) / sigma[reference] * amplitude
        phi = np.zeros((self.cell.n, self.N))
        phi[:, 1] = sig.real
        phi[:, 2] = -sig.imag
        return self.join(phi, np.zeros_like(phi))
