"""numba kernels of the harmonic-balance residual (internal; loaded on first use).

The equations :mod:`pendula.nonlinear._residual` derives, with the synthesis of their
samples and the analysis back, as loops: for real arrays (the residual) and complex ones
(the complex-step derivatives of the Jacobian), each compiled once. No BLAS call: the
products are (n, 2H + 1) by (2H + 1, M), far too small for a threaded BLAS, which on a
loaded machine spends more time waiting for its threads than computing (a continuation
step at n = 1000 took 36 ms in numpy's products with two threads against under 1 ms with
one).
"""

import numpy as np

from ..core._numba import load_numba

nb = load_numba()

__all__ = ["samples", "analyse", "time_residual", "derivative_coefficients"]


@nb.njit(cache=True)
def analyse(S, Ep):
    # coefficients (n, N) of the samples S (n, M) by the analysis Ep (N, M)
    n, M = S.shape
    N = Ep.shape[0]
    out = np.zeros((n, N), dtype=S.dtype)
    for i in range(n):
        for k in range(N):
            acc = S[i, 0] * Ep[k, 0]
            for t in range(1, M):
                acc += S[i, t] * Ep[k, t]
            out[i, k] = acc
    return out


@nb.njit(cache=True)
def derivative_coefficients(C, omega):
    # coefficients of d/dt of the series C (n, N) at frequency omega: a cos + b sin ->
    # k omega (b cos - a sin)
    n, N = C.shape
    out = np.zeros_like(C)
    for i in range(n):
        for k in range(1, (N - 1) // 2 + 1):
            a = C[i, 2 * k - 1]
            b = C[i, 2 * k]
            out[i, 2 * k - 1] = k * omega * b
            out[i, 2 * k] = -k * omega * a
    return out


@nb.njit(cache=True)
def time_residual(l, m, gS, joints, drag, phi, dphi, ddphi, tau, V, xdd):
    # (Rn, Rd, l sin phi, f^x) at every sample (n, M); ``drag`` includes kappa m_i
    n, M = phi.shape
    dt = phi.dtype
    s = np.empty((n, M), dtype=dt)
    c = np.empty((n, M), dtype=dt)
    fx = np.zeros((n, M), dtype=dt)
    fy = np.zeros((n, M), dtype=dt)
    for i in range(n):
        for t in range(M):
            # from the half angle: two transcendentals, and 1 - cos = 2 h^2 exactly
            h = np.sin(0.5 * phi[i, t])
            q = np.cos(0.5 * phi[i, t])
            s[i, t] = 2.0 * h * q
            c[i, t] = 1.0 - 2.0 * h * h
            fx[i, t] = (gS[i] + tau[i, t]) * s[i, t]
            fy[i, t] = tau[i, t] * c[i, t] - 2.0 * gS[i] * h * h  # g S (1 - cos)
    # the rod below pulls back: subtract link i + 1's terms
    gx = np.empty((n, M), dtype=dt)
    gy = np.empty((n, M), dtype=dt)
    for i in range(n):
        for t in range(M):
            bx = fx[i + 1, t] if i + 1 < n else 0.0
            by = fy[i + 1, t] if i + 1 < n else 0.0
            gx[i, t] = fx[i, t] - bx
            gy[i, t] = fy[i, t] - by
    has_joints = False
    for i in range(n):
        if joints[i] != 0.0:
            has_joints = True
    if has_joints:
        tq = np.empty((n, M), dtype=dt)
        for i in range(n):
            for t in range(M):
                above = dphi[i - 1, t] if i > 0 else 0.0
                tq[i, t] = joints[i] * (dphi[i, t] - above)
        Pc = np.empty((n, M), dtype=dt)
        Ps = np.empty((n, M), dtype=dt)
        for i in range(n):
            for t in range(M):
                below = tq[i + 1, t] if i + 1 < n else 0.0
                P = (below - tq[i, t]) / l[i]
                Pc[i, t] = P * c[i, t]
                Ps[i, t] = P * s[i, t]
        for i in range(n):
            for t in range(M):
                bc = Pc[i + 1, t] if i + 1 < n else 0.0
                bs = Ps[i + 1, t] if i + 1 < n else 0.0
                gx[i, t] -= Pc[i, t] - bc
                gy[i, t] += Ps[i, t] - bs
    for i in range(n):
        inv = 1.0 / m[i]
        d = drag[i]
        for t in range(M):
            gx[i, t] = (gx[i, t] - d * V[i, t]) * inv
            gy[i, t] = gy[i, t] * inv
    Rn = np.empty((n, M), dtype=dt)
    Rd = np.empty((n, M), dtype=dt)
    Rs = np.empty((n, M), dtype=dt)
    for i in range(n):
        for t in range(M):
            ax = gx[i - 1, t] if i > 0 else xdd[t]
            ay = gy[i - 1, t] if i > 0 else 0.0
            dx = gx[i, t] - ax
            dy = gy[i, t] - ay
            Rn[i, t] = -dx * c[i, t] + dy * s[i, t] - l[i] * ddphi[i, t]
            Rd[i, t] = -dx * s[i, t] - dy * c[i, t] + l[i] * dphi[i, t] * dphi[i, t]
            Rs[i, t] = l[i] * s[i, t]
    return Rn, Rd, Rs, gx


@nb.njit(cache=True)
def samples(Z, omega, E):
    # the time samples (n, M) of phi, phi', phi'', tau and X' from the coefficients Z
    # (n, 3, N) of (phi, tau, X), at frequency omega, in one pass
    n = Z.shape[0]
    N = Z.shape[2]
    M = E.shape[0]
    H = (N - 1) // 2
    dt = Z.dtype
    out = np.zeros((5, n, M), dtype=dt)
    for i in range(n):
        for t in range(M):
            p0 = Z[i, 0, 0] * E[t, 0]
            t0 = Z[i, 1, 0] * E[t, 0]
            p1 = 0.0 * p0
            p2 = 0.0 * p0
            v = 0.0 * p0
            for k in range(1, H + 1):
                c = E[t, 2 * k - 1]
                sn = E[t, 2 * k]
                a = Z[i, 0, 2 * k - 1]
                b = Z[i, 0, 2 * k]
                kw = k * omega
                p0 += a * c + b * sn
                p1 += kw * (b * c - a * sn)
                p2 -= kw * kw * (a * c + b * sn)
                t0 += Z[i, 1, 2 * k - 1] * c + Z[i, 1, 2 * k] * sn
                v += kw * (Z[i, 2, 2 * k] * c - Z[i, 2, 2 * k - 1] * sn)
            out[0, i, t] = p0
            out[1, i, t] = p1
            out[2, i, t] = p2
            out[3, i, t] = t0
            out[4, i, t] = v
    return out
