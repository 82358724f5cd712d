"""numba kernels of the harmonic-balance residual (internal; loaded on first use).

The equations :mod:`pendula.nonlinear._residual` derives, with the synthesis of their
samples and the analysis back, as loops: for real arrays (the residual) and complex ones
(the complex-step derivatives of the Jacobian), each compiled once. The samples are kept
time-major, ``(M, n)``: every loop then runs innermost along the chain, contiguous and
long (n links, not M = 8 (H + 1) samples), and vectorises (the synthesis 3x and the
analysis 3x faster than link-major loops at n = 1000, 5 harmonics, bit for bit the same
sums). No BLAS call: the products are (n, 2H + 1) by (2H + 1, M), far too small for a
threaded BLAS, which on a loaded machine spends more time waiting for its threads than
computing (a continuation step at n = 1000 took 36 ms in numpy's products with two threads
against under 1 ms with one).
"""

import numpy as np

from ..core._numba import load_numba

nb = load_numba()

__all__ = [
    "samples", "analyse", "time_residual", "derivative_coefficients",
    "angle_tension_derivatives",
]  # fmt: skip


@nb.njit(cache=True)
def analyse(S, Ep):
    # coefficients (n, N) of the samples S (M, n) by the analysis Ep (N, M)
    M, n = S.shape
    N = Ep.shape[0]
    outT = np.zeros((N, n), dtype=S.dtype)
    for k in range(N):
        o = outT[k]
        for t in range(M):
            e = Ep[k, t]
            st = S[t]
            for i in range(n):
                o[i] += e * st[i]
    return np.ascontiguousarray(outT.T)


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


@nb.njit(cache=True, inline="always")
def _rod(phi, tau, gS):
    # (sin, cos, f^x, f^y) of one rod: from the half angle, two transcendentals, and
    # 1 - cos = 2 h^2 exactly (f^y = tau cos - g S (1 - cos))
    h = np.sin(0.5 * phi)
    q = np.cos(0.5 * phi)
    sn = 2.0 * h * q
    c = 1.0 - 2.0 * h * h
    return sn, c, (gS + tau) * sn, tau * c - 2.0 * gS * h * h


@nb.njit(cache=True)
def time_residual(l, m, gS, joints, drag, phi, dphi, ddphi, tau, V, xdd):
    # (Rn, Rd, l sin phi, f^x) at every sample (M, n); ``drag`` includes kappa m_i
    M, n = phi.shape
    dt = phi.dtype
    s = np.empty((M, n), dtype=dt)
    c = np.empty((M, n), dtype=dt)
    fx = np.empty((M, n), dtype=dt)
    fy = np.empty((M, n), dtype=dt)
    for t in range(M):
        for i in range(n):
            s[t, i], c[t, i], fx[t, i], fy[t, i] = _rod(phi[t, i], tau[t, i], gS[i])
    # the rod below pulls back: subtract link i + 1's terms
    gx = np.empty((M, n), dtype=dt)
    gy = np.empty((M, n), dtype=dt)
    for t in range(M):
        for i in range(n - 1):
            gx[t, i] = fx[t, i] - fx[t, i + 1]
            gy[t, i] = fy[t, i] - fy[t, i + 1]
        gx[t, n - 1] = fx[t, n - 1]
        gy[t, n - 1] = fy[t, n - 1]
    has_joints = False
    for i in range(n):
        if joints[i] != 0.0:
            has_joints = True
    if has_joints:
        tq = np.empty((M, n), dtype=dt)
        for t in range(M):
            for i in range(n):
                above = dphi[t, i - 1] if i > 0 else 0.0
                tq[t, i] = joints[i] * (dphi[t, i] - above)
        Pc = np.empty((M, n), dtype=dt)
        Ps = np.empty((M, n), dtype=dt)
        for t in range(M):
            for i in range(n):
                below = tq[t, i + 1] if i + 1 < n else 0.0
                P = (below - tq[t, i]) / l[i]
                Pc[t, i] = P * c[t, i]
                Ps[t, i] = P * s[t, i]
        for t in range(M):
            for i in range(n):
                bc = Pc[t, i + 1] if i + 1 < n else 0.0
                bs = Ps[t, i + 1] if i + 1 < n else 0.0
                gx[t, i] -= Pc[t, i] - bc
                gy[t, i] += Ps[t, i] - bs
    for t in range(M):
        for i in range(n):
            inv = 1.0 / m[i]
            gx[t, i] = (gx[t, i] - drag[i] * V[t, i]) * inv
            gy[t, i] = gy[t, i] * inv
    Rn = np.empty((M, n), dtype=dt)
    Rd = np.empty((M, n), dtype=dt)
    Rs = np.empty((M, n), dtype=dt)
    for t in range(M):
        for i in range(n):
            ax = gx[t, i - 1] if i > 0 else xdd[t]
            ay = gy[t, i - 1] if i > 0 else 0.0
            dx = gx[t, i] - ax
            dy = gy[t, i] - ay
            Rn[t, i] = -dx * c[t, i] + dy * s[t, i] - l[i] * ddphi[t, i]
            Rd[t, i] = -dx * s[t, i] - dy * c[t, i] + l[i] * dphi[t, i] * dphi[t, i]
            Rs[t, i] = l[i] * s[t, i]
    return Rn, Rd, Rs, gx


@nb.njit(cache=True)
def samples(ZT, omega, E):
    # the time samples (5, M, n) of phi, phi', phi'', tau and X' from the coefficients ZT
    # (3, N, n) of (phi, tau, X), at frequency omega, in one pass
    N, n = ZT.shape[1], ZT.shape[2]
    M = E.shape[0]
    H = (N - 1) // 2
    out = np.zeros((5, M, n), dtype=ZT.dtype)
    for t in range(M):
        p0 = out[0, t]
        p1 = out[1, t]
        p2 = out[2, t]
        t0 = out[3, t]
        v = out[4, t]
        e0 = E[t, 0]
        A0 = ZT[0, 0]
        T0 = ZT[1, 0]
        for i in range(n):
            p0[i] = A0[i] * e0
            t0[i] = T0[i] * e0
        for k in range(1, H + 1):
            c = E[t, 2 * k - 1]
            sn = E[t, 2 * k]
            kw = k * omega
            A = ZT[0, 2 * k - 1]
            B = ZT[0, 2 * k]
            TA = ZT[1, 2 * k - 1]
            TB = ZT[1, 2 * k]
            XA = ZT[2, 2 * k - 1]
            XB = ZT[2, 2 * k]
            for i in range(n):
                u = A[i] * c + B[i] * sn
                p0[i] += u
                p1[i] += kw * (B[i] * c - A[i] * sn)
                p2[i] -= kw * kw * u
                t0[i] += TA[i] * c + TB[i] * sn
                v[i] += kw * (XB[i] * c - XA[i] * sn)
    return out


@nb.njit(cache=True)
def angle_tension_derivatives(l, m, gS, drag, phi, tau, V, xdd, lo, out):
    # the derivatives of the time residuals (Rn, Rd, l sin phi, f^x) of links lo, lo + 1, ..
    # (out's rows, out[r, part, variable, offset, sample]) with respect to the angle
    # (variable 0) and the tension (variable 3) of links i - 1, i, i + 1 (offsets 0, 1, 2),
    # in closed form, for the chain without joint dampers (width 1): rod j enters
    # dx_i = g^x_i - g^x_{i-1} and dy_i through f_j = ((gS + tau) sin, tau cos - gS (1 -
    # cos))_j, weighted -1 / m_{i-1}, 1 / m_i + 1 / m_{i-1}, -1 / m_i for j = i - 1, i, i + 1
    M, n = phi.shape
    for t in range(M):
        for r in range(out.shape[0]):
            i = lo + r
            first, last = i == 0, i == n - 1
            inv = 1.0 / m[i]
            inv_up = 0.0 if first else 1.0 / m[i - 1]
            s, c, fx, fy = _rod(phi[t, i], tau[t, i], gS[i])
            Tc = gS[i] + tau[t, i]
            fxb = fyb = sb = cb = Tb = 0.0
            if not last:
                sb, cb, fxb, fyb = _rod(phi[t, i + 1], tau[t, i + 1], gS[i + 1])
                Tb = gS[i + 1] + tau[t, i + 1]
            gx = (fx - fxb - drag[i] * V[t, i]) * inv
            gy = (fy - fyb) * inv
            su = cu = Tu = 0.0
            if first:
                dx, dy = gx - xdd[t], gy
            else:
                su, cu, fxu, fyu = _rod(phi[t, i - 1], tau[t, i - 1], gS[i - 1])
                Tu = gS[i - 1] + tau[t, i - 1]
                dx = gx - (fxu - fx - drag[i - 1] * V[t, i - 1]) * inv_up
                dy = gy - (fyu - fy) * inv_up
            for o in range(3):
                if (o == 0 and first) or (o == 2 and last):
                    continue
                if o == 0:
                    a, sj, cj, T = -inv_up, su, cu, Tu
                elif o == 1:
                    a, sj, cj, T = inv + inv_up, s, c, Tc
                else:
                    a, sj, cj, T = -inv, sb, cb, Tb
                # the angle: d f_j / d phi_j = (T cos, -T sin)_j; the tension: (sin, cos)_j
                ex, ey = a * T * cj, -a * T * sj
                rn, rd = -c * ex + s * ey, -s * ex - c * ey
                if o == 1:  # and through Rn's and Rd's own cos, sin
                    rn += dx * s + dy * c
                    rd += -dx * c + dy * s
                    out[r, 2, 0, 1, t] = l[i] * c
                    out[r, 3, 0, 1, t] = T * cj * inv
                    out[r, 3, 3, 1, t] = sj * inv
                elif o == 2:
                    out[r, 3, 0, 2, t] = -T * cj * inv
                    out[r, 3, 3, 2, t] = -sj * inv
                out[r, 0, 0, o, t] = rn
                out[r, 1, 0, o, t] = rd
                ex, ey = a * sj, a * cj
                out[r, 0, 3, o, t] = -c * ex + s * ey
                out[r, 1, 3, o, t] = -s * ex - c * ey
