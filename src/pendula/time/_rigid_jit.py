"""numba kernels of the planar nonlinear dynamics of rigid-body chains (internal; imported on
first use only).

The articulated-body recursion for a chain of revolute joints with a prescribed cart
acceleration, in the absolute angles ``phi_k`` (from the downward vertical). Body ``k``
(link and bob) has mass ``mu_k``, first moment ``ms_k = mu_k s_k`` and transverse inertia
``I_k`` about joint ``k``. Its direction is ``e_k = (-sin phi_k, -cos phi_k)`` and
``n_k = de_k/dphi_k``; joint ``k + 1`` accelerates as
``a_{k+1} = a_k + l_k (phi_k'' n_k - phi_k'^2 e_k)``.

Backward pass (bottom up): the force ``F_k`` that body ``k - 1`` (or the cart) exerts on the
subchain from body ``k`` down is affine in the acceleration of joint ``k``,
``F_k = A_k a_k + b_k`` with the 2 x 2 articulated mass ``A_k``. The moment balance of body
``k`` about its joint,
``I_k phi_k'' = n_k . (ms_k (g - a_k) - l_k F_{k+1} + l_k f_k) + tau_k``
(``f_k`` the drag on bob ``k``, ``tau_k`` the joint dampers' generalised torque), with
``F_{k+1} = A_{k+1} a_{k+1} + b_{k+1}`` gives ``phi_k'' = eta_k - G_k . a_k``; Newton's law of
the body then gives ``A_k = mu_k 1 + A_{k+1} - w w^T / D`` and ``b_k``, where
``D = I_k + l_k^2 n^T A_{k+1} n`` and ``w = ms_k n + l_k A_{k+1} n``. Forward pass (top
down): ``a_1`` is the cart's acceleration; each ``phi_k''`` and ``a_{k+1}`` in turn. About
60 flops per link, no matrix beyond 2 x 2: O(n) per evaluation. The joint forces
``|F_k|`` (the rods' tensions for point masses) are returned for the RK4 step control.
"""

import numpy as np

from ..core._numba import load_numba
from ._nonlinear_jit import advance, buffers, flags, stage, start, step_status

nb = load_numba()

__all__ = ["rhs", "rhs_alloc", "rk4"]


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def rhs(phi, dphi, xdd, xd, mu, ms, inertia, l, g, c, cd, wk, wa, force, out, forces=True):
    # wk (n, 5): gx, gy, eta, sin, cos; wa (n, 5): a11, a12, a22, bx, by, for the joint
    # forces (only when ``forces``); separate arrays, so that a pass streams what it uses
    n = phi.size
    dragged = flags(c, cd)[1]
    # drag on each bob's absolute horizontal velocity, into out (free until the end)
    # (a separate pass only with drag: otherwise the sines are taken in the backward pass)
    vx = xd
    if dragged:
        for i in range(n):
            s_ = np.sin(phi[i])
            c_ = np.cos(phi[i])
            wk[i, 3] = s_
            wk[i, 4] = c_
            vx -= l[i] * c_ * dphi[i]
            out[i] = -cd[i] * vx
    a11 = 0.0
    a12 = 0.0
    a22 = 0.0
    bx = 0.0
    by = 0.0
    for k in range(n - 1, -1, -1):
        if dragged:
            s_ = wk[k, 3]
            c_ = wk[k, 4]
        else:
            s_ = np.sin(phi[k])
            c_ = np.cos(phi[k])
            wk[k, 3] = s_
            wk[k, 4] = c_
        ex, ey = -s_, -c_
        nx, ny = -c_, s_
        w2 = dphi[k] * dphi[k]
        lk = l[k]
        tau = -c[k] * (dphi[k] - (dphi[k - 1] if k > 0 else 0.0))
        if k + 1 < n:
            tau += c[k + 1] * (dphi[k + 1] - dphi[k])
        anx = a11 * nx + a12 * ny
        any_ = a12 * nx + a22 * ny
        aex = a11 * ex + a12 * ey
        aey = a12 * ex + a22 * ey
        d = inertia[k] + lk * lk * (nx * anx + ny * any_)
        wx = ms[k] * nx + lk * anx
        wy = ms[k] * ny + lk * any_
        fdx = out[k] if dragged else 0.0
        r = -ms[k] * g * ny + lk * lk * w2 * (nx * aex + ny * aey)
        r += -lk * (nx * bx + ny * by) + lk * nx * fdx + tau
        inv = 1.0 / d
        eta = r * inv
        gx = wx * inv
        gy = wy * inv
        # the articulated mass and bias seen at joint k
        nex = ms[k] * ex + lk * aex
        ney = ms[k] * ey + lk * aey
        bx = wx * eta - w2 * nex + bx - fdx
        by = wy * eta - w2 * ney + by + mu[k] * g
        a11 = mu[k] + a11 - wx * gx
        a12 = a12 - wx * gy
        a22 = mu[k] + a22 - wy * gy
        wk[k, 0] = gx
        wk[k, 1] = gy
        wk[k, 2] = eta
        if forces:
            wa[k, 0] = a11
            wa[k, 1] = a12
            wa[k, 2] = a22
            wa[k, 3] = bx
            wa[k, 4] = by
    ax = xdd
    ay = 0.0
    for k in range(n):
        acc = wk[k, 2] - wk[k, 0] * ax - wk[k, 1] * ay
        if forces:
            fx = wa[k, 0] * ax + wa[k, 1] * ay + wa[k, 3]
            fy = wa[k, 1] * ax + wa[k, 2] * ay + wa[k, 4]
            force[k] = np.sqrt(fx * fx + fy * fy)
        out[k] = acc
        s_ = wk[k, 3]
        c_ = wk[k, 4]
        w2 = dphi[k] * dphi[k]
        ax += l[k] * (-acc * c_ + w2 * s_)
        ay += l[k] * (acc * s_ + w2 * c_)


@nb.njit(cache=True)
def rhs_alloc(phi, dphi, xdd, xd, mu, ms, inertia, l, g, c, cd):
    n = phi.size
    out = np.empty(n)
    wk, wa = np.empty((n, 5)), np.empty((n, 5))
    rhs(phi, dphi, xdd, xd, mu, ms, inertia, l, g, c, cd, wk, wa, np.empty(n), out)
    return out


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def rk4(
    phi0, dphi0, acc, vel, dt, substeps, nout, mu, ms, inertia, l, g, c, cd, rest, w_rest, limit
):
    # Fixed-step RK4 as pendula.time._nonlinear_jit.rk4: acc and vel at every half step;
    # returns phi, dphi at the outputs, a status (0 done, 1 step too large, 2 not finite),
    # the step reached and the frequency estimate (at-rest top frequency scaled by
    # sqrt(max |F_k| / rest_k), plus the largest spin rate).
    n = phi0.size
    phi_out, dphi_out, y, v = start(phi0, dphi0, nout)
    wk = np.empty((n, 5))
    wa = np.empty((n, 5))
    f = np.empty(n)
    k1, k2, k3, k4, yt, vt, v2, v3 = buffers(n)
    h = dt
    step = 0
    for o in range(1, nout):
        for _ in range(substeps):
            j = 2 * step
            rhs(y, v, acc[j], vel[j], mu, ms, inertia, l, g, c, cd, wk, wa, f, k1)
            ratio = 0.0
            for i in range(n):
                ratio = max(ratio, f[i] / rest[i])
            status, w = step_status(h, w_rest, ratio, v, limit)
            if status:
                return phi_out[:o], dphi_out[:o], status, step, w
            stage(y, v, 0.5 * h, v, 0.5 * h, k1, yt, v2)
            rhs(yt, v2, acc[j + 1], vel[j + 1], mu, ms, inertia, l, g, c, cd, wk, wa, f, k2, False)
            stage(y, v, 0.5 * h, v2, 0.5 * h, k2, yt, v3)
            rhs(yt, v3, acc[j + 1], vel[j + 1], mu, ms, inertia, l, g, c, cd, wk, wa, f, k3, False)
            stage(y, v, h, v3, h, k3, yt, vt)
            rhs(yt, vt, acc[j + 2], vel[j + 2], mu, ms, inertia, l, g, c, cd, wk, wa, f, k4, False)
            advance(y, v, h, v2, v3, vt, k1, k2, k3, k4)
            step += 1
        phi_out[o] = y
        dphi_out[o] = v
    return phi_out, dphi_out, 0, step, 0.0
