"""The exact response of every mass to the cart's motion, per unit cart displacement.

One O(n) elimination per frequency in the beaded-string form (see
:mod:`pendula.frequency._string`): tridiagonal for no damping, Rayleigh damping and drag,
pentadiagonal with joint dampers, modal superposition for a modal damping ratio.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ..core.errors import ParameterError
from ..core.units import check_memory
from ..model.damping import Damping
from ._string import string_banded, string_tridiagonal

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["string_parts", "string_response", "Response"]

Response = tuple[
    NDArray[np.complex128], NDArray[np.complex128], NDArray[np.complex128], NDArray[np.bool_]
]


def string_parts(chain: Chain, damping: Damping) -> tuple[NDArray[np.float64], ...]:
    """``(kd, kl, cd, cl1, cl2, m, c, fk, fc)``: the string's stiffness ``K_u`` (diagonal,
    sub-diagonal ``kl[i] = K[i, i-1]``), its damping ``C_u`` (diagonal and the two
    sub-diagonals), bead masses, drag, and ``K_u 1``, ``C_u 1 - c`` (the forcing of the
    absolute positions), each assembled without cancellation."""
    lin = chain.linear()
    n = chain.n
    k = lin.springs
    m = lin.bead_masses
    c = damping.drag_coefficients(n) if damping.has_drag else np.zeros(n)
    knext = np.concatenate((k[1:], [0.0]))
    kd = k + knext
    kl = np.concatenate(([0.0], -k[1:]))
    b = damping.beta
    cd = b * kd + c + damping.alpha * m
    cl1 = b * kl
    cl2 = np.zeros(n)
    fk = np.zeros(n)
    fk[0] = k[0]
    fc = damping.alpha * m
    fc[0] += b * k[0]
    if damping.has_joints:
        # C_J = T^T C_phi T, phi = T u: (T u)_i = (u_i - u_{i-1}) / l_i
        from scipy.sparse import diags

        ell = chain.lengths
        T = diags([1.0 / ell, -1.0 / ell[1:]], [0, -1], format="csr")
        pd, po = damping.phi_damping_tridiagonal(chain)
        Cp = diags([po, pd, po], [-1, 0, 1], format="csr")
        CJ = (T.T @ Cp @ T).todia()
        get = {int(o): d for o, d in zip(CJ.offsets, CJ.data, strict=True)}
        # dia storage: data[k, j] holds A[j - offset, j]
        z = np.zeros(n)
        cd = cd + get.get(0, z)
        sub1 = get.get(-1, z)  # A[j+1, j] at data[j]
        sub2 = get.get(-2, z)
        cl1 = cl1 + np.concatenate(([0.0], sub1[:-1]))
        cl2 = cl2 + np.concatenate(([0.0, 0.0], sub2[:-2])) if n > 2 else cl2
        # C_J 1 = T^T C_phi e_1 / l_1 (T 1 = e_1 / l_1)
        y = np.zeros(n)
        y[0] = pd[0]
        if n > 1:
            y[1] = po[0]
        fc = fc + np.asarray(T.T @ y) / ell[0]
    return kd, kl, cd, cl1, cl2, m, c, fk, fc


def string_response(
    chain: Chain, omegas: NDArray[np.float64], idx: NDArray[np.int64], damping: Damping
) -> Response:
    """``(X, u, phi, resonant)`` per unit cart displacement at the masses ``idx`` (0-based,
    ascending), shape (frequency, len(idx)); ``resonant`` flags frequencies exactly at an
    undamped natural frequency (where the response is infinite)."""
    n = chain.n
    lengths = chain.lengths
    if damping.zeta > 0:
        return _modal(chain, omegas, idx, damping.zeta)
    lin = chain.linear()
    m = lin.bead_masses
    if damping.alpha and not damping.has_drag:
        # alpha M = dampers alpha m_i from every mass to the cart. The rigid motion
        # X = xi x (xi = i w alpha / (i w alpha - w^2)) satisfies every bead's equation but
        # the top link's (its spring and joint damper), so X = xi x + (1 - xi) X_T, where X_T
        # is the motion driven by a unit top displacement with those dampers grounded (as
        # drag): no subtraction anywhere.
        grounded = Damping(joints=damping.joint_values, drag=damping.alpha * m, beta=damping.beta)
        X, u, phi, res = string_response(chain, omegas, idx, grounded)
        w = omegas[:, None]
        with np.errstate(invalid="ignore", divide="ignore"):
            den = 1j * w * damping.alpha - w**2
            xi = np.where(w == 0, 0.0j, 1j * w * damping.alpha / den)  # each on its own:
            one_xi = np.where(w == 0, 1.0 + 0j, -(w**2) / den)  # no 1 - xi is formed
        return xi + one_xi * X, one_xi * u, one_xi * phi, res
    if damping.has_joints:
        parts = string_parts(chain, damping)
        return string_banded(parts, omegas, lengths, idx)
    c = damping.drag_coefficients(n) if damping.has_drag else np.zeros(n)
    return string_tridiagonal(lin.springs, m, c, damping.alpha, damping.beta, omegas, lengths, idx)


def _modal(
    chain: Chain, omegas: NDArray[np.float64], idx: NDArray[np.int64], zeta: float
) -> Response:
    """Modal superposition (the modes' shapes are needed: O(n^2)). ``X_i / x`` is summed as
    ``sum_k gamma_k psi_ik (w_k^2 + 2 i zeta w_k w) / d_k`` (``sum_k gamma_k psi_ik = 1``):
    no ``1 - ...`` is formed, but the modal sum itself cancels where the payload is still."""
    n = chain.n
    check_memory(8.0 * n * n * 3, f"modal damping of {n} modes")
    if chain.n < 1:  # pragma: no cover
        raise ParameterError("chain", "at least one link", n)
    md = chain.modes(shapes=True)
    assert md.angles is not None
    P = md.angles  # (mode, link), P M P^T = I
    gamma = P @ chain.linear().forcing
    Pu = np.cumsum(P * chain.lengths, axis=1)
    wk = md.omega
    nf = omegas.size
    X = np.empty((nf, idx.size), dtype=complex)
    u = np.empty_like(X)
    phi = np.empty_like(X)
    for start in range(0, nf, 64):
        w = omegas[start : start + 64, None]
        d = wk**2 - w**2 + 2j * zeta * wk * w
        h = gamma * (-(w**2)) / d  # per unit displacement
        phi[start : start + 64] = h @ P[:, idx]
        u[start : start + 64] = h @ Pu[:, idx]
        X[start : start + 64] = (gamma * (wk**2 + 2j * zeta * wk * w) / d) @ Pu[:, idx]
    return X, u, phi, np.zeros(nf, dtype=bool)
