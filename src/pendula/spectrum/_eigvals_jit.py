"""numba kernels of :mod:`pendula.spectrum.eigvals` (internal; imported on first use only).

Top-level functions, so that numba's on-disk cache works for the kernels that call others.
``error_model="numpy"``: no zero-division checks in the sweeps, so that the lanes vectorise
(a zero pivot is replaced by -pivmin before the division anyway).
"""

import numpy as np

from ..core._numba import load_numba

nb = load_numba()

__all__ = ["counts", "laguerre", "inverse_trace"]

_jit = nb.njit(cache=True, error_model="numpy")
_pjit = nb.njit(cache=True, parallel=True, error_model="numpy")


@_jit
def count_sweep(d, e2, x, pivmin, c):
    nl = x.size
    q = np.empty(nl)
    for k in range(nl):
        qk = d[0] - x[k]
        qk = qk if abs(qk) >= pivmin else -pivmin
        q[k] = qk
        c[k] = qk < 0
    for i in range(1, d.size):
        di = d[i]
        ei = e2[i - 1]
        for k in range(nl):
            qk = di - x[k] - ei / q[k]
            qk = qk if abs(qk) >= pivmin else -pivmin
            q[k] = qk
            c[k] += qk < 0


@_jit
def count_sweep_ldl(D, dl2, x, pivmin, c):
    # Sturm count of L D L^T - x I by the stationary qd transform (dstqds): the pivots
    # D+_j = D_j + s_j, s_j+1 = dl2_j s_j / D+_j - x, dl2_j = D_j l_j^2; mixed relatively
    # stable, so small eigenvalues keep their relative accuracy
    nl = x.size
    s = np.empty(nl)
    for k in range(nl):
        s[k] = -x[k]
        c[k] = 0
    for j in range(D.size - 1):
        dj = D[j]
        lj = dl2[j]
        for k in range(nl):
            qk = dj + s[k]
            qk = qk if abs(qk) >= pivmin else -pivmin
            c[k] += qk < 0
            t = s[k] / qk
            # inf / inf after a pivot of -pivmin: the limit is 1 (as LAPACK's dlaneg)
            t = t if t == t else 1.0
            s[k] = lj * t - x[k]
    for k in range(nl):
        qk = D[D.size - 1] + s[k]
        qk = qk if abs(qk) >= pivmin else -pivmin
        c[k] += qk < 0


@_pjit
def counts(d, e2, xs, pivmin, lanes, ldl):
    # ldl: (d, e2) are (D, dl2) of a factored L D L^T
    m = xs.size
    out = np.empty(m, dtype=np.int64)
    nblk = (m + lanes - 1) // lanes
    for blk in nb.prange(nblk):
        j0 = blk * lanes
        w = min(m, j0 + lanes) - j0
        x = np.full(lanes, xs[j0])  # idle lanes run along (see laguerre)
        x[:w] = xs[j0 : j0 + w]
        c = np.empty(lanes, dtype=np.int64)
        if ldl:
            count_sweep_ldl(d, e2, x, pivmin, c)
        else:
            count_sweep(d, e2, x, pivmin, c)
        out[j0 : j0 + w] = c[:w]
    return out


@_jit
def laguerre_sweep(d, e2, x, pivmin, c, s1, s2, r, a, b):
    # pivots q_i, a_i = q_i'/q_i, b_i = q_i''/q_i; S1 = sum a_i, S2 = sum a_i^2 - b_i
    nl = x.size
    for k in range(nl):
        qk = d[0] - x[k]
        qk = qk if abs(qk) >= pivmin else -pivmin
        rk = 1.0 / qk
        c[k] = qk < 0
        r[k] = rk
        a[k] = -rk
        b[k] = 0.0
        s1[k] = -rk
        s2[k] = rk * rk
    for i in range(1, d.size):
        di = d[i]
        ei = e2[i - 1]
        for k in range(nl):
            rp = r[k]
            ap = a[k]
            qk = di - x[k] - ei * rp
            qk = qk if abs(qk) >= pivmin else -pivmin
            rk = 1.0 / qk
            ak = (ei * ap * rp - 1.0) * rk
            bk = ei * rp * (b[k] - 2.0 * ap * ap) * rk
            s1[k] += ak
            s2[k] += ak * ak - bk
            c[k] += qk < 0
            r[k] = rk
            a[k] = ak
            b[k] = bk


@_jit
def laguerre_sweep_ldl(D, dl2, e2, x, pivmin, c, s1, s2, s, sp, spp):
    # as laguerre_sweep for L D L^T - x I through the stationary qd transform: s_j and its
    # derivatives s', s'' (D+_j' = s_j'); e2_j = dl2_j D_j is the squared off-diagonal
    nl = x.size
    for k in range(nl):
        s[k] = -x[k]
        sp[k] = -1.0
        spp[k] = 0.0
        c[k] = 0
        s1[k] = 0.0
        s2[k] = 0.0
    for j in range(D.size - 1):
        dj = D[j]
        lj = dl2[j]
        ej = e2[j]
        for k in range(nl):
            qk = dj + s[k]
            qk = qk if abs(qk) >= pivmin else -pivmin
            rk = 1.0 / qk
            ak = sp[k] * rk
            bk = spp[k] * rk
            s1[k] += ak
            s2[k] += ak * ak - bk
            c[k] += qk < 0
            t = s[k] * rk
            t = t if t == t else 1.0  # as in count_sweep_ldl
            s[k] = lj * t - x[k]
            sp[k] = ej * ak * rk - 1.0
            spp[k] = ej * rk * (bk - 2.0 * ak * ak)
    for k in range(nl):
        qk = D[D.size - 1] + s[k]
        qk = qk if abs(qk) >= pivmin else -pivmin
        rk = 1.0 / qk
        ak = sp[k] * rk
        s1[k] += ak
        s2[k] += ak * ak - spp[k] * rk
        c[k] += qk < 0


@_pjit
def laguerre(d, e2, dl2, ldl, idx, lo, hi, clo, chi, pivmin, rtol, atol, maxit, lanes, nchunks):
    # ldl: d is D and dl2 = D l^2 of a factored L D L^T (e2 = dl2 D either way)
    # eigenvalue idx[s] (0-based) in [lo[s], hi[s]], clo/chi the Sturm counts there.
    # Each chunk of eigenvalues runs `lanes` at a time; a finished lane takes the next.
    m = idx.size
    n = d.size
    out = np.empty(m)
    iters = np.zeros(m, dtype=np.int64)
    rstag = 4.0 * 2.220446049250313e-16 * np.sqrt(n)
    for ch in nb.prange(nchunks):
        start = ch * m // nchunks
        stop = (ch + 1) * m // nchunks
        if stop <= start:
            continue
        nl = lanes  # idle lanes run along: fewer than 16 would not vectorise
        slot = np.full(nl, -1, dtype=np.int64)
        x = np.full(nl, lo[start])
        L = np.empty(nl)
        H = np.empty(nl)
        J = np.empty(nl, dtype=np.int64)
        # side: 0/1 if x is below/above lambda_j after a Laguerre step, -1 after bisection
        side = np.empty(nl, dtype=np.int64)
        prev = np.empty(nl)  # the last Laguerre step
        # mode: 0 Laguerre, 1 probing beyond a stagnating Laguerre estimate, 2 bisection
        mode = np.zeros(nl, dtype=np.int64)
        origin = np.zeros(nl, dtype=np.int64)  # the side a probe started from
        ps = np.zeros(nl)  # the probe's step
        c = np.empty(nl, dtype=np.int64)
        s1 = np.empty(nl)
        s2 = np.empty(nl)
        r = np.empty(nl)
        a = np.empty(nl)
        b = np.empty(nl)
        nxt = start
        active = 0
        for k in range(nl):
            if nxt < stop:
                slot[k] = nxt
                nxt += 1
                active += 1
        while active > 0:
            for k in range(nl):
                s = slot[k]
                if s >= 0 and iters[s] == 0:
                    # a new eigenvalue in this lane: start at the end of its bracket that
                    # is adjacent to it, if any (Laguerre then converges monotonically)
                    J[k] = idx[s]
                    L[k] = lo[s]
                    H[k] = hi[s]
                    side[k] = -1
                    prev[k] = np.inf
                    mode[k] = 0
                    if clo[s] == idx[s]:
                        x[k] = lo[s]
                    elif chi[s] == idx[s] + 1:
                        x[k] = hi[s]
                    else:
                        x[k] = 0.5 * (lo[s] + hi[s])
            if ldl:
                laguerre_sweep_ldl(d, dl2, e2, x, pivmin, c, s1, s2, r, a, b)
            else:
                laguerre_sweep(d, e2, x, pivmin, c, s1, s2, r, a, b)
            for k in range(nl):
                s = slot[k]
                if s < 0:
                    continue
                iters[s] += 1
                xk = x[k]
                j = J[k]
                ck = c[k]
                if ck > j:
                    H[k] = min(H[k], xk)
                else:
                    L[k] = max(L[k], xk)
                xn = np.nan
                g = s1[k]
                disc = (n - 1) * (n * s2[k] - g * g)
                sq = np.sqrt(disc) if disc > 0 else 0.0
                if ck == j:  # lambda_j is the adjacent root on the right
                    den = g - sq
                    if den < 0:
                        xn = xk - n / den
                elif ck == j + 1:  # ... on the left
                    den = g + sq
                    if den > 0:
                        xn = xk - n / den
                step = abs(xn - xk)
                tol = rtol * abs(xk) + atol
                if ldl:
                    # the derivative sums of a long chain carry rounding of about
                    # sqrt(n) eps relative: a Laguerre step below it is converged
                    tol = max(tol, rstag * abs(xk))
                finished = False
                value = xn
                here = 1 if ck > j else 0
                inside = xn > L[k] and xn < H[k]
                bisect = False
                if H[k] - L[k] <= rtol * max(abs(L[k]), abs(H[k])) + atol:
                    finished = True
                    value = 0.5 * (L[k] + H[k])
                elif mode[k] == 0:
                    if step <= tol:
                        finished = True
                    elif side[k] >= 0 and side[k] != here and not ldl:
                        # a Laguerre step crossed lambda_j, which exact arithmetic never
                        # does: x is within rounding of it
                        finished = True
                        value = xk if not np.isfinite(xn) else xn
                    elif inside and (step <= 0.9 * prev[k] or (side[k] >= 0 and side[k] != here)):
                        # (factored form: after a crossing, the bracket is the last step;
                        # go on from the other side)
                        side[k] = here
                        prev[k] = step
                        x[k] = xn
                    elif ldl and inside and step <= 1e-8 * abs(xk):
                        # close, but the steps no longer shrink (the derivative sums have
                        # reached their rounding level): probe beyond the estimate, with
                        # doubling steps, until the Sturm count flips; then bisect
                        mode[k] = 1
                        origin[k] = here
                        ps[k] = 2.0 * (xn - xk)
                        x[k] = xk + ps[k]
                        if not (x[k] > L[k] and x[k] < H[k]):
                            bisect = True
                    else:
                        bisect = True  # the step leaves the bracket, or creeps
                elif mode[k] == 1 and here == origin[k]:
                    ps[k] *= 2.0
                    x[k] = xk + ps[k]
                    if not (x[k] > L[k] and x[k] < H[k]):
                        bisect = True
                else:
                    mode[k] = 2
                    bisect = True
                if bisect:
                    if ldl and L[k] > 0 and H[k] > 4.0 * L[k]:
                        # a bracket over decades: bisect the logarithm (relative accuracy
                        # for eigenvalues far below the norm)
                        x[k] = np.sqrt(L[k]) * np.sqrt(H[k])
                    else:
                        x[k] = 0.5 * (L[k] + H[k])
                    side[k] = -1
                    prev[k] = np.inf
                if not finished and iters[s] >= maxit:
                    finished = True
                    value = x[k]
                if finished:
                    out[s] = min(max(value, L[k]), H[k])
                    if nxt < stop:
                        slot[k] = nxt
                        nxt += 1
                    else:
                        slot[k] = -1
                        active -= 1
    return out, iters


@_jit
def inverse_trace(D, dl2):
    # trace((L D L^T)^-1) = sum_j r_j / D_j, r_j the squared norm of row j of L^-1:
    # r_1 = 1, r_j+1 = 1 + l_j^2 r_j, l_j^2 = dl2_j / D_j (all terms positive, so the sum
    # is relatively accurate); its inverse is a lower bound of the smallest eigenvalue
    r = 1.0
    tr = 1.0 / D[0]
    for j in range(D.size - 1):
        r = 1.0 + dl2[j] / D[j] * r
        tr += r / D[j + 1]
    return tr
