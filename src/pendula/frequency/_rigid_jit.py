"""numba kernel of the rigid-body frequency response (internal; imported on first use).

``Z = K + i w C - w^2 M`` with ``K`` and ``M`` tridiagonal and ``C`` pentadiagonal (joint
dampers), in the offsets ``u`` of :mod:`pendula.model.rigid`; two right-hand sides, one
for the offsets and one for the absolute positions (``Z u = (-w^2 b + i w c) x``,
``Z X = (f_k + i w f_c + w^2 f_m) x``), eliminated from the payload up without pivoting
(the continued fraction of the string), frequencies in parallel.

:func:`rigid_tridiagonal` is the string's continued fraction (see
:mod:`pendula.frequency._string`) with the springs ``kappa_j = k_j (1 + i w beta) +
(w^2 - i w alpha) e_j`` and the node masses ``b`` (no joint dampers): every output without
subtraction. Both kernels also serve the point-mass chain (``e = 0``: ``md = b = m``,
``ml = fm = 0``), where they add exact zeros and so give its recursion bit for bit.
"""

import numpy as np

from ..core._numba import load_numba

nb = load_numba()

__all__ = ["rigid_banded", "rigid_tridiagonal"]

_EPS = 2.220446049250313e-16


@nb.njit(cache=True, parallel=True)
def rigid_banded(
    kd, kl, md, ml, cd, cl1, cl2, b, c, fk, fc, fm, w, lengths, idx, nthreads
):  # pragma: no cover - compiled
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
                A0[i] = kd[i] + iw * cd[i] - w2 * md[i]
                A1[i] = kl[i] + iw * cl1[i] - w2 * ml[i]
                RU[i] = iw * c[i] - w2 * b[i]
                RX[i] = fk[i] + iw * fc[i] + w2 * fm[i]
            for i in range(n - 1):
                B1[i] = A1[i + 1]
            for j in range(n - 1, -1, -1):
                piv = A0[j]
                if piv == 0:
                    if j == 0:
                        flag[f] = True
                    piv = (abs(kd[j]) + w2 * abs(md[j]) + 1e-300) * _EPS + 0j
                    A0[j] = piv
                a2 = iw * cl2[j]
                if j >= 1:
                    fct = B1[j - 1] / piv
                    A0[j - 1] -= fct * A1[j]
                    A1[j - 1] -= fct * a2
                    RU[j - 1] -= fct * RU[j]
                    RX[j - 1] -= fct * RX[j]
                if j >= 2:
                    fct = a2 / piv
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
                # the better conditioned of the two differences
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


@nb.njit(cache=True, parallel=True)
def rigid_tridiagonal(
    k, e, m, c, alpha, kf, ew, jw, lam, lengths, idx, nthreads
):  # pragma: no cover - compiled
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
                kt = k[i] * q + ew[f] * e[i]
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
