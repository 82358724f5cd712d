"""numba kernels of the full nonlinear equations (internal; imported on first use only).

Newton's law for each mass with the tensions of the rods above and below it, and the rods'
length constraints differentiated twice, give a tridiagonal system for the tensions; the
angular accelerations then follow from the components normal to the rods. Joint dampers
enter as known forces normal to the rods (a generalised torque ``Q_i`` on ``phi_i`` is a
force ``Q_i / l_i`` on mass ``i`` along the rod's normal, reacted at mass ``i - 1``).

Drag (``cd``, N s/m per mass) is a *horizontal* force ``F_i = -cd_i X_i'`` on mass ``i``,
``X_i' = x' - sum_{k<=i} l_k cos(phi_k) phi_k'`` its absolute horizontal velocity: the same
dampers to the ground as in the linear model (:class:`pendula.Damping`), so the small-
amplitude limit is the linear one exactly. Its generalised forces are
``Q_j = sum_i F_i dX_i/dphi_j = l_j cos(phi_j) sum_{i>=j} cd_i X_i'`` (a suffix sum, O(n)),
added to the joint torques; the power ``sum_i F_i X_i' = -sum_i cd_i X_i'^2`` is never
positive (with the cart at rest the energy decays monotonically).
"""

import numpy as np

from ..core._numba import load_numba

nb = load_numba()

__all__ = [
    "advance", "buffers", "flags", "rhs", "rhs_alloc", "rk4", "stage", "start", "step_status",
]  # fmt: skip

# Top-level functions: numba's disk cache fails for jitted closures that call closures.
# flags, start, buffers, stage, advance and step_status are shared with the rigid-body and
# spherical kernels.


@nb.njit(cache=True)
def flags(c, cd):
    # (any joint damper, any drag): the terms are skipped when absent
    damped = False
    dragged = False
    for i in range(c.size):
        if c[i] != 0.0:
            damped = True
        if cd[i] != 0.0:
            dragged = True
    return damped, dragged


@nb.njit(cache=True)
def start(y0, v0, nout):
    # the outputs (nout, size) with the initial state in row 0, and the running state
    y_out = np.zeros((nout, y0.size))
    v_out = np.zeros((nout, y0.size))
    y = y0.copy()
    v = v0.copy()
    y_out[0] = y
    v_out[0] = v
    return y_out, v_out, y, v


@nb.njit(cache=True)
def buffers(m):
    # the RK4 work arrays k1, k2, k3, k4, yt, vt, v2, v3 of size m
    return (np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m), np.empty(m),
            np.empty(m), np.empty(m))  # fmt: skip


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def stage(y, v, hy, ky, hv, kv, yt, vt):
    # an RK4 stage's state: yt = y + hy ky, vt = v + hv kv
    for i in range(y.size):
        yt[i] = y[i] + hy * ky[i]
        vt[i] = v[i] + hv * kv[i]


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def advance(y, v, h, v2, v3, vt, k1, k2, k3, k4):
    # the RK4 step from the stages' rates (v, v2, v3, vt) and accelerations (k1 .. k4)
    for i in range(y.size):
        y[i] += h / 6.0 * (v[i] + 2 * v2[i] + 2 * v3[i] + vt[i])
        v[i] += h / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i])


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def step_status(h, w_rest, ratio, v, limit):
    # the frequency estimate (at-rest top frequency scaled by sqrt(ratio) plus the largest
    # spin rate |v_i|) and the status: 0 the step is fine, 1 too large, 2 not finite
    spin = 0.0
    for i in range(v.size):
        spin = max(spin, abs(v[i]))
    w = w_rest * np.sqrt(ratio) + spin
    if not np.isfinite(w):
        return 2, w
    if h * w > limit:
        return 1, w
    return 0, w


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def rhs(phi, dphi, xdd, xd, im, il, l, g, c, cd, T, sd, piv, cc, rr, P, out):
    # Forward pass: sines/cosines of the angle differences (one sin and one cos per link),
    # the tension equations and their elimination; backward pass: the tensions; last, the
    # angular accelerations. im = 1/m, il = 1/l. Work arrays:
    # T tensions, sd sin(phi[i+1] - phi[i]), piv pivots, cc super-diagonal
    # (-cos(phi[i+1] - phi[i]) / m[i]), rr eliminated right-hand side, P damper forces.
    # xd is the cart's velocity, cd the drag coefficients (used only when nonzero).
    n = phi.size
    damped, dragged = flags(c, cd)
    if damped:
        for i in range(n):
            q = -c[i] * (dphi[i] - (dphi[i - 1] if i > 0 else 0.0))
            if i + 1 < n:
                q += c[i + 1] * (dphi[i + 1] - dphi[i])
            P[i] = q * il[i]
    else:
        for i in range(n):
            P[i] = 0.0
    if dragged:
        # cd_i X_i' into rr (free until the forward pass), then its suffix sums
        vx = xd
        for i in range(n):
            vx -= l[i] * np.cos(phi[i]) * dphi[i]
            rr[i] = cd[i] * vx
        tail = 0.0
        for i in range(n - 1, -1, -1):
            tail += rr[i]
            P[i] += np.cos(phi[i]) * tail
    s_i = np.sin(phi[0])
    c_i = np.cos(phi[0])
    s0, c0 = s_i, c_i
    for i in range(n):
        r = l[i] * dphi[i] * dphi[i]
        if i + 1 < n:
            s1 = np.sin(phi[i + 1])
            c1 = np.cos(phi[i + 1])
            sd[i] = s1 * c_i - c1 * s_i
            cc[i] = -(c1 * c_i + s1 * s_i) * im[i]
            s_i, c_i = s1, c1
            r += P[i + 1] * sd[i] * im[i]
        if i == 0:
            r += g * c0 + xdd * s0
            piv[0] = im[0]
            rr[0] = r
        else:
            r -= P[i - 1] * sd[i - 1] * im[i - 1]
            inv = 1.0 / piv[i - 1]
            piv[i - 1] = inv  # keep reciprocals: the backward pass only multiplies
            w = cc[i - 1] * inv  # sub-diagonal a_i = cc[i-1] (symmetric)
            piv[i] = im[i] + im[i - 1] - w * cc[i - 1]
            rr[i] = r - w * rr[i - 1]
    piv[n - 1] = 1.0 / piv[n - 1]

    T[n - 1] = rr[n - 1] * piv[n - 1]
    for i in range(n - 2, -1, -1):
        T[i] = (rr[i] - cc[i] * T[i + 1]) * piv[i]
    # angular accelerations from the components normal to the rods
    for i in range(n):
        a = P[i] * im[i]
        if i + 1 < n:
            a += T[i + 1] * sd[i] * im[i] + P[i + 1] * cc[i]
        if i == 0:
            a += -g * s0 + xdd * c0
        else:
            a += (-T[i - 1] * sd[i - 1] + P[i]) * im[i - 1] + P[i - 1] * cc[i - 1]
        out[i] = a * il[i]


@nb.njit(cache=True)
def rhs_alloc(phi, dphi, xdd, xd, m, l, g, c, cd):
    n = phi.size
    out = np.empty(n)
    rhs(
        phi,
        dphi,
        xdd,
        xd,
        1.0 / m,
        1.0 / l,
        l,
        g,
        c,
        cd,
        np.empty(n),
        np.zeros(n),
        np.empty(n),
        np.zeros(n),
        np.empty(n),
        np.empty(n),
        out,
    )
    return out


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def rk4(phi0, dphi0, acc, vel, dt, substeps, nout, m, l, g, c, cd, rest, w_rest, limit):
    # Fixed-step RK4; acc and vel hold the cart's acceleration and velocity at every half
    # step (2 * substeps * (nout - 1) + 1 samples). Returns phi, dphi at the output times,
    # a status (0 done, 1 step too large for the current frequencies, 2 not finite), the
    # step reached and the frequency estimate there. The current top frequency is bounded
    # by the at-rest one scaled by sqrt(max tension / rest tension) (the string's springs
    # are T_i / l_i), plus the largest spin rate |phi_i'|.
    n = phi0.size
    phi_out, dphi_out, y, v = start(phi0, dphi0, nout)
    T = np.empty(n)
    a = np.zeros(n)
    b = np.empty(n)
    cc = np.zeros(n)
    rt = np.empty(n)
    P = np.empty(n)
    k1, k2, k3, k4, yt, vt, v2, v3 = buffers(n)
    h = dt
    step = 0
    im = 1.0 / m
    il = 1.0 / l
    for o in range(1, nout):
        for _ in range(substeps):
            j = 2 * step
            rhs(y, v, acc[j], vel[j], im, il, l, g, c, cd, T, a, b, cc, rt, P, k1)
            ratio = 0.0
            for i in range(n):
                ratio = max(ratio, abs(T[i]) / rest[i])
            status, w = step_status(h, w_rest, ratio, v, limit)
            if status:
                return phi_out[:o], dphi_out[:o], status, step, w
            stage(y, v, 0.5 * h, v, 0.5 * h, k1, yt, v2)
            rhs(yt, v2, acc[j + 1], vel[j + 1], im, il, l, g, c, cd, T, a, b, cc, rt, P, k2)
            stage(y, v, 0.5 * h, v2, 0.5 * h, k2, yt, v3)
            rhs(yt, v3, acc[j + 1], vel[j + 1], im, il, l, g, c, cd, T, a, b, cc, rt, P, k3)
            stage(y, v, h, v3, h, k3, yt, vt)
            rhs(yt, vt, acc[j + 2], vel[j + 2], im, il, l, g, c, cd, T, a, b, cc, rt, P, k4)
            advance(y, v, h, v2, v3, vt, k1, k2, k3, k4)
            step += 1
        phi_out[o] = y
        dphi_out[o] = v
    return phi_out, dphi_out, 0, step, 0.0
