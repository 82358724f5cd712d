"""The exact response of every mass to the cart's motion, per unit cart displacement.

One O(n) elimination per frequency in the beaded-string form (see
:mod:`pendula.frequency._string`): tridiagonal for no damping, Rayleigh damping and drag,
pentadiagonal with joint dampers, modal superposition for a modal damping ratio.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from ..core.units import check_memory
from ..model.damping import Damping
from ._string import string_banded, string_tridiagonal

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["string_parts", "string_response", "joint_bands", "Response"]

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
        dcd, dcl1, dcl2, dfc = joint_bands(chain, damping)
        cd, cl1, cl2, fc = cd + dcd, cl1 + dcl1, cl2 + dcl2, fc + dfc
    return kd, kl, cd, cl1, cl2, m, c, fk, fc


def joint_bands(
    chain: Chain, damping: Damping
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The joint dampers in the masses' coordinates, ``C_J = T^T C_phi T`` with
    ``phi = T u``, ``(T u)_i = (u_i - u_{i-1}) / l_i``: its diagonal, first and second
    sub-diagonals (stored as the banded solvers read them: row ``i`` holds ``A[i, i-1]``,
    ``A[i, i-2]``) and the cart's forcing ``C_J 1 = T^T C_phi e_1 / l_1``."""
    from scipy.sparse import diags

    n = chain.n
    ell = chain.lengths
    T = diags([1.0 / ell, -1.0 / ell[1:]], [0, -1], format="csr")
    pd, po = damping.phi_damping_tridiagonal(chain)
    Cp = diags([po, pd, po], [-1, 0, 1], format="csr")
    CJ = (T.T @ Cp @ T).todia()
    get = {int(o): d for o, d in zip(CJ.offsets, CJ.data, strict=True)}
    # dia storage: data[k, j] holds A[j - offset, j]
    z = np.zeros(n)
    sub1 = get.get(-1, z)  # A[j+1, j] at data[j]
    sub2 = get.get(-2, z)
    cl1 = np.concatenate(([0.0], sub1[:-1]))
    cl2 = np.concatenate(([0.0, 0.0], sub2[:-2])) if n > 2 else np.zeros(n)
    y = np.zeros(n)
    y[0] = pd[0]
    if n > 1:
        y[1] = po[0]
    return get.get(0, z), cl1, cl2, np.asarray(T.T @ y) / ell[0]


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


def _twisted_shapes(
    k: NDArray[np.float64], m: NDArray[np.float64], lam: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Mode shapes of the string in the offsets, ``(v, v_i - v_{i-1})`` of shape (bead,
    mode), from the twisted factorisation at each eigenvalue (the pivots from the top
    ``p_i`` and from the payload ``q_i``, each with its complement by its own recursion; the
    twist where ``gamma_i = k_i sigma_{i-1} + k_{i+1} s_{i+1} - lambda m_i`` is least), so
    that every component, localised modes included, is as accurate as the eigenvalue."""
    n = k.size
    nm = lam.size
    kn = np.concatenate((k, [0.0]))
    eps = 2.220446049250313e-16
    p = np.empty((n, nm))
    sig = np.empty((n, nm))  # 1 - k_{i+1} / p_i
    prev = np.ones(nm)
    for i in range(n):
        piv = kn[i + 1] + k[i] * prev - lam * m[i]
        piv = np.where(piv == 0, (kn[i + 1] + k[i] + lam * m[i]) * eps, piv)
        p[i] = piv
        prev = (k[i] * prev - lam * m[i]) / piv
        sig[i] = prev
    q = np.empty((n, nm))
    s_ = np.empty((n, nm))  # 1 - k_i / q_i
    nxt = np.zeros(nm)
    for i in range(n - 1, -1, -1):
        E = kn[i + 1] * nxt - lam * m[i]
        piv = k[i] + E
        piv = np.where(piv == 0, (k[i] + np.abs(E)) * eps, piv)
        q[i] = piv
        nxt = E / piv
        s_[i] = nxt
    sig_prev = np.vstack([np.ones((1, nm)), sig[:-1]])
    s_next = np.vstack([s_[1:], np.zeros((1, nm))])
    gamma = k[:, None] * sig_prev + kn[1:, None] * s_next - lam * m[:, None]
    tw = np.argmin(np.abs(gamma), axis=0)
    v = np.zeros((n, nm))
    cols = np.arange(nm)
    v[tw, cols] = 1.0
    for i in range(n - 2, -1, -1):  # upwards from the twist: v_i = (k_{i+1} / p_i) v_{i+1}
        up = i < tw
        v[i] = np.where(up, kn[i + 1] / p[i] * v[i + 1], v[i])
    for i in range(1, n):  # downwards: v_i = (k_i / q_i) v_{i-1}
        down = i > tw
        v[i] = np.where(down, k[i] / q[i] * v[i - 1], v[i])
    # differences without subtraction: above the twist v_i - v_{i-1} = v_i sigma_{i-1}
    # (v_{i-1} = (1 - sigma_{i-1}) v_i); below it v_i - v_{i-1} = -s_i v_{i-1}
    dv = np.empty((n, nm))
    dv[0] = v[0]
    for i in range(1, n):
        dv[i] = np.where(i <= tw, v[i] * sig[i - 1], -s_[i] * v[i - 1])
    return v, dv


def _modal(
    chain: Chain, omegas: NDArray[np.float64], idx: NDArray[np.int64], zeta: float
) -> Response:
    """Modal superposition, O(n^2) for the shapes. Each mode's shape in the offsets comes
    from the same ratio recursion from the payload up as the response, at its eigenvalue
    (``v_i = r_2 ... r_i``, ``v_i - v_{i-1} = v_{i-1} lambda t_i``): no subtraction, so the
    shapes are as accurate as the eigenvalues. ``X_i / x`` is summed as
    ``sum_k c_ik (w_k^2 + 2 i zeta w_k w) / d_k`` (``sum_k c_ik = 1``): no ``1 - ...``
    is formed, but the modal sum itself cancels where the payload is still."""
    n = chain.n
    check_memory(8.0 * n * n * 4, f"modal damping of {n} modes")
    lin = chain.linear()
    k, m = lin.springs, lin.bead_masses
    wk = np.asarray(chain.modes().omega, dtype=float)
    lam = wk**2
    v, dv = _twisted_shapes(k, m, lam)
    norm = np.einsum("i,ik->k", m, v * v)
    part = (m @ v) / norm  # participation per unit cart acceleration
    cu = v[idx] * part  # residues of u_i / a, (mass, mode)
    cp = dv[idx] * part / chain.lengths[idx, None]
    nf = omegas.size
    X = np.empty((nf, idx.size), dtype=complex)
    u = np.empty_like(X)
    phi = np.empty_like(X)
    for start in range(0, nf, 64):
        w = omegas[start : start + 64, None]
        d = lam - w**2 + 2j * zeta * wk * w
        h = -(w**2) / d  # per unit displacement
        phi[start : start + 64] = h @ cp.T
        u[start : start + 64] = h @ cu.T
        X[start : start + 64] = ((lam + 2j * zeta * wk * w) / d) @ cu.T
    return X, u, phi, np.zeros(nf, dtype=bool)
