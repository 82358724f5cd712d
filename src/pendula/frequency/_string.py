"""Compiled O(n) kernels of the exact frequency response in the beaded-string form (internal).

The chain is the beaded string of bead masses ``m_i`` and springs ``k_i = g S_i / l_i`` hung
from the cart. With the offsets ``u = x 1 - X`` (``X`` the absolute horizontal positions),

    Z u = (-w^2 m + i w c) x,      Z X = (Z 1 + w^2 m - i w c) x,
    Z = K_u + i w C_u - w^2 diag(m),

the same matrix for both. ``C_u`` holds the spring dampers (Rayleigh ``beta K``), the
dampers to the cart (``alpha M``: ``alpha m_i`` on ``u_i'``), the drag ``c_i`` (to the
ground, on ``X_i'``) and the joint dampers (pentadiagonal).

:func:`string_tridiagonal` eliminates from the payload up without pivoting, which is the
continued fraction of the ratios ``r_i = X_i / X_{i-1}`` (for ``alpha = 0``), carried with
``s_i = 1 - r_i`` by its own recursion:

    E_i = -w^2 m_i + i w (c_i + alpha m_i) + k~_{i+1} s_{i+1},   den_i = k~_i + E_i,
    r_i = k~_i / den_i,   s_i = E_i / den_i,

(``k~ = k (1 + i w beta)``), and, with dampers to the cart, ``sigma_i = 1 - r_i - g_i``
(``F_i = -w^2 m_i + i w c_i + k~_{i+1} sigma_{i+1}``) and ``g_i``, the part of ``X_i``
driven through those dampers. Then from the top, with no subtraction when ``alpha = 0``:

    X_i = r_i X_{i-1} + g_i x,   u_i = sigma_i x + r_i u_{i-1},   l_i phi_i = s_i X_{i-1} - g_i x.

The heavy payload needs no special care: every step scales with the masses below it, so
nothing of size ``rho`` is added to something of size 1 except where the physics does.
A pivot that is exactly zero (a resonance of the sub-chain below, i.e. a zero of the motion
above) is replaced by a relative ``eps`` (a backward error of the size of round-off); at the
top it is a resonance of the chain and the frequency is flagged.

:func:`string_banded` does the same elimination for the pentadiagonal ``Z`` of joint dampers,
with both right-hand sides; each output then comes from its own solve, and ``phi`` from the
better conditioned of ``X_{i-1} - X_i`` and ``u_i - u_{i-1}``.
"""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core._numba import load_numba, threads

__all__ = ["string_tridiagonal", "string_banded"]

_EPS = 2.220446049250313e-16


@cache
def _compiled() -> dict[str, Any]:
    nb = load_numba()

    @nb.njit(cache=True, parallel=True)
    def tridiagonal(k, m, c, alpha, kf, jw, lam, lengths, idx, nthreads):  # pragma: no cover
        n = k.size
        nf = lam.size
        zero = kf[0] * 0
        one = zero + 1.0
        X_out = np.empty((nf, idx.size), dtype=kf.dtype)
        u_out = np.empty((nf, idx.size), dtype=kf.dtype)
        p_out = np.empty((nf, idx.size), dtype=kf.dtype)
        flag = np.zeros(nf, dtype=np.bool_)
        has_alpha = alpha != 0.0
        nt = min(nthreads, nf)
        for t in nb.prange(nt):
            R = np.empty(n, dtype=kf.dtype)
            S = np.empty(n, dtype=kf.dtype)
            SG = np.empty(n, dtype=kf.dtype)
            G = np.empty(n, dtype=kf.dtype)
            for f in range(t, nf, nt):
                q = kf[f]
                iw = jw[f]
                w2 = lam[f]
                ks = zero
                s_nx = zero
                sg_nx = zero
                g_nx = zero
                for i in range(n - 1, -1, -1):
                    kt = k[i] * q
                    base = iw * c[i] - w2 * m[i]
                    a = iw * (alpha * m[i])
                    E = base + a + ks * s_nx
                    den = kt + E
                    if den == 0:
                        if i == 0:
                            flag[f] = True
                        den = zero + (abs(kt) + abs(E)) * _EPS
                        if den == 0:
                            den = zero + 1e-300
                    inv = one / den
                    R[i] = kt * inv
                    S[i] = E * inv
                    s_nx = S[i]
                    if has_alpha:
                        sg = (base + ks * sg_nx) * inv
                        g = (a + ks * g_nx) * inv
                        SG[i] = sg
                        G[i] = g
                        sg_nx = sg
                        g_nx = g
                    ks = kt
                Xp = one
                up = zero
                j = 0
                for i in range(n):
                    if has_alpha:
                        Xi = R[i] * Xp + G[i]
                        ui = SG[i] + R[i] * up
                        d1 = S[i] * Xp
                        d2 = S[i] * up
                        if abs(d1) + abs(G[i]) <= abs(SG[i]) + abs(d2):
                            dl = d1 - G[i]
                        else:
                            dl = SG[i] - d2
                    else:
                        Xi = R[i] * Xp
                        ui = S[i] + R[i] * up
                        dl = S[i] * Xp
                    while j < idx.size and idx[j] == i:
                        X_out[f, j] = Xi
                        u_out[f, j] = ui
                        p_out[f, j] = dl / lengths[i]
                        j += 1
                    Xp = Xi
                    up = ui
        return X_out, u_out, p_out, flag

    @nb.njit(cache=True, parallel=True)
    def banded(kd, kl, cd, cl1, cl2, m, c, fk, fc, w, lengths, idx, nthreads):  # pragma: no cover
        # Z = K + i w C - w^2 m, K tridiagonal (kd, kl: kl[i] = Z[i, i-1]), C pentadiagonal
        # (cd, cl1, cl2: cl2[i] = C[i, i-2]); rhs_u = -w^2 m + i w c, rhs_X = fk + i w fc.
        n = kd.size
        nf = w.size
        X_out = np.empty((nf, idx.size), dtype=np.complex128)
        u_out = np.empty((nf, idx.size), dtype=np.complex128)
        p_out = np.empty((nf, idx.size), dtype=np.complex128)
        flag = np.zeros(nf, dtype=np.bool_)
        nt = min(nthreads, nf)
        for t in nb.prange(nt):
            A0 = np.empty(n, dtype=np.complex128)
            A1 = np.empty(n, dtype=np.complex128)
            B1 = np.empty(n, dtype=np.complex128)
            RU = np.empty(n, dtype=np.complex128)
            RX = np.empty(n, dtype=np.complex128)
            for f in range(t, nf, nt):
                iw = 1j * w[f]
                w2 = w[f] * w[f]
                for i in range(n):
                    A0[i] = kd[i] + iw * cd[i] - w2 * m[i]
                    A1[i] = kl[i] + iw * cl1[i]
                    RU[i] = iw * c[i] - w2 * m[i]
                    RX[i] = fk[i] + iw * fc[i]
                for i in range(n - 1):
                    B1[i] = A1[i + 1]
                for j in range(n - 1, -1, -1):
                    piv = A0[j]
                    if piv == 0:
                        if j == 0:
                            flag[f] = True
                        piv = (abs(kd[j]) + w2 * m[j] + 1e-300) * _EPS + 0j
                        A0[j] = piv
                    a2 = iw * cl2[j]
                    if j >= 1:
                        fct = B1[j - 1] / piv
                        A0[j - 1] -= fct * A1[j]
                        A1[j - 1] -= fct * a2
                        RU[j - 1] -= fct * RU[j]
                        RX[j - 1] -= fct * RX[j]
                    if j >= 2:
                        fct = (iw * cl2[j]) / piv
                        B1[j - 2] -= fct * A1[j]
                        A0[j - 2] -= fct * a2
                        RU[j - 2] -= fct * RU[j]
                        RX[j - 2] -= fct * RX[j]
                x1 = 1.0 + 0j
                x2 = 1.0 + 0j
                v1 = 0j
                v2 = 0j
                jj = 0
                for i in range(n):
                    a2 = iw * cl2[i]
                    if i == 0:
                        Xi = RX[0] / A0[0]
                        ui = RU[0] / A0[0]
                    elif i == 1:
                        Xi = (RX[1] - A1[1] * x1) / A0[1]
                        ui = (RU[1] - A1[1] * v1) / A0[1]
                    else:
                        Xi = (RX[i] - A1[i] * x1 - a2 * x2) / A0[i]
                        ui = (RU[i] - A1[i] * v1 - a2 * v2) / A0[i]
                    dX = x1 - Xi if i > 0 else 1.0 - Xi
                    du = ui - v1
                    sX = abs(x1) + abs(Xi) if i > 0 else 1.0 + abs(Xi)
                    su = abs(ui) + abs(v1)
                    # relative cancellation of each difference: take the better one
                    if abs(dX) * su >= abs(du) * sX:
                        dl = dX
                    else:
                        dl = du
                    while jj < idx.size and idx[jj] == i:
                        X_out[f, jj] = Xi
                        u_out[f, jj] = ui
                        p_out[f, jj] = dl / lengths[i]
                        jj += 1
                    x2 = x1
                    x1 = Xi
                    v2 = v1
                    v1 = ui
        return X_out, u_out, p_out, flag

    return {"tridiagonal": tridiagonal, "banded": banded}


Arrays = tuple[
    NDArray[np.complex128], NDArray[np.complex128], NDArray[np.complex128], NDArray[np.bool_]
]


def _f(a: Any) -> NDArray[np.float64]:
    return np.ascontiguousarray(a, dtype=float)


def string_tridiagonal(
    springs: NDArray[np.float64],
    masses: NDArray[np.float64],
    drag: NDArray[np.float64],
    alpha: float,
    beta: float,
    omegas: NDArray[np.float64],
    lengths: NDArray[np.float64],
    idx: NDArray[np.int64],
) -> Arrays:
    """``(X, u, phi)`` per unit cart displacement at beads ``idx`` (0-based, ascending) and
    the flag of frequencies exactly at an undamped resonance; real arithmetic when there is
    no damping."""
    w = _f(omegas)
    damped = bool(alpha or beta or np.any(drag))
    if damped:
        kf = 1.0 + 1j * w * float(beta)
        jw = 1j * w
    else:
        kf = np.ones_like(w)
        jw = np.zeros_like(w)
    X, u, p, flag = _compiled()["tridiagonal"](
        _f(springs), _f(masses), _f(drag), float(alpha), kf, jw, w * w, _f(lengths),
        np.ascontiguousarray(idx, dtype=np.int64), threads(),
    )  # fmt: skip
    return (
        np.asarray(X, dtype=complex),
        np.asarray(u, dtype=complex),
        np.asarray(p, dtype=complex),
        np.asarray(flag),
    )


def string_banded(
    parts: tuple[NDArray[np.float64], ...],
    omegas: NDArray[np.float64],
    lengths: NDArray[np.float64],
    idx: NDArray[np.int64],
) -> Arrays:
    """The same for the pentadiagonal string (joint dampers); ``parts`` from
    :func:`pendula.frequency.damped.string_parts`."""
    X, u, p, flag = _compiled()["banded"](
        *(_f(a) for a in parts), _f(omegas), _f(lengths),
        np.ascontiguousarray(idx, dtype=np.int64), threads(),
    )  # fmt: skip
    return X, u, p, np.asarray(flag)
