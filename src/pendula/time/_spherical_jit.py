"""numba kernels of the nonlinear dynamics of spherical chains in 3D (internal; imported on
first use only).

Each link swings about a 2-DOF spherical joint; its direction (z up) is
``e = (-sin a cos b, -sin b, -cos a cos b)`` in absolute Cardan angles ``(a, b)`` = (alpha,
beta) (``b = 0``: the planar chain in the x-z plane with ``phi = a``; ``a = 0``: in the y-z
plane with ``phi = b``). The tangents ``t_a = (-cos a, 0, sin a)`` and
``t_b = (sin a sin b, -cos b, cos a sin b)`` are orthonormal and normal to ``e``;
``e' = cos b a' t_a + b' t_b`` and the tangential part of ``e''`` is
``xi_1 t_a + xi_2 t_b`` with ``xi_1 = cos b a'' - 2 sin b a' b'`` and
``xi_2 = b'' + sin b cos b a'^2``; the angles are singular only where ``cos b = 0`` (a link
horizontal along y), far from the hanging state.

A body (link and bob) is symmetric about its axis and its spin about that axis is free and
decoupled (the joints are ball joints: no torque about the axis; an axisymmetric body keeps
its axial spin), taken zero: the angular velocity is ``e x e'`` and only the transverse
inertia acts. The recursion is the articulated-body algorithm for ball joints: the force
on the subchain below joint ``k`` is ``F_k = A_k a_k + b_k`` with a 3 x 3 articulated mass;
the moment balance about joint ``k`` in the tangent plane is a 2 x 2 solve. Joint dampers
act through the Rayleigh function ``1/2 sum c_k |w_k - w_{k-1}|^2`` on the links' angular
velocities ``w_k``; drag is horizontal on each bob's absolute velocity. O(n) per
evaluation.
"""

import numpy as np

from ..core._numba import load_numba
from ._nonlinear_jit import advance, buffers, flags, stage, start, step_status

nb = load_numba()

__all__ = ["rhs", "rhs_alloc", "rk4"]

# work arrays (separate, so that the passes stream only what they use):
# wk (n, NW): 0-5 G (2 x 3, row major), 6-7 eta, 8-11 sin a, cos a, sin b, cos b;
# wa (n, 9): A (a00 a01 a02 a11 a12 a22), b (for the joint forces);
# wd (n, 5): omega (joint dampers), drag force (x, y)
NW = 12


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def _trig(al, be, wk, i):
    # sin a, cos a, sin b, cos b of link i, kept in wk[i, 8:12] for the later passes
    sa = np.sin(al[i])
    ca = np.cos(al[i])
    sb = np.sin(be[i])
    cb = np.cos(be[i])
    wk[i, 8] = sa
    wk[i, 9] = ca
    wk[i, 10] = sb
    wk[i, 11] = cb
    return sa, ca, sb, cb


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def rhs(
    al,
    be,
    da,
    db,
    xdd,
    ydd,
    xd,
    yd,
    mu,
    ms,
    inertia,
    l,
    g,
    c,
    cd,
    wk,
    wa,
    wd,
    force,
    oa,
    ob,
    forces=True,
):
    # the joint forces (and the columns 12-20) only when ``forces``
    n = al.size
    damped, dragged = flags(c, cd)
    vx = xd
    vy = yd
    pre = damped or dragged  # else the sines are taken in the backward pass
    for i in range(n if pre else 0):
        sa, ca, sb, cb = _trig(al, be, wk, i)
        # e' = cb a' t_a + b' t_b
        p = cb * da[i]
        q = db[i]
        edx = -p * ca + q * sa * sb
        edy = -q * cb
        edz = p * sa + q * ca * sb
        if damped:
            ex, ey, ez = -sa * cb, -sb, -ca * cb
            wd[i, 0] = ey * edz - ez * edy
            wd[i, 1] = ez * edx - ex * edz
            wd[i, 2] = ex * edy - ey * edx
        if dragged:
            vx += l[i] * edx
            vy += l[i] * edy
            wd[i, 3] = -cd[i] * vx
            wd[i, 4] = -cd[i] * vy
        else:
            wd[i, 3] = 0.0
            wd[i, 4] = 0.0
    a00 = 0.0
    a01 = 0.0
    a02 = 0.0
    a11 = 0.0
    a12 = 0.0
    a22 = 0.0
    b0 = 0.0
    b1 = 0.0
    b2 = 0.0
    for k in range(n - 1, -1, -1):
        if pre:
            sa = wk[k, 8]
            ca = wk[k, 9]
            sb = wk[k, 10]
            cb = wk[k, 11]
        else:
            sa, ca, sb, cb = _trig(al, be, wk, k)
        ex, ey, ez = -sa * cb, -sb, -ca * cb
        t0x, t0y, t0z = -ca, 0.0, sa
        t1x, t1y, t1z = sa * sb, -cb, ca * sb
        w2 = cb * cb * da[k] * da[k] + db[k] * db[k]
        lk = l[k]
        # A t_a, A t_b, A e
        p0x = a00 * t0x + a01 * t0y + a02 * t0z
        p0y = a01 * t0x + a11 * t0y + a12 * t0z
        p0z = a02 * t0x + a12 * t0y + a22 * t0z
        p1x = a00 * t1x + a01 * t1y + a02 * t1z
        p1y = a01 * t1x + a11 * t1y + a12 * t1z
        p1z = a02 * t1x + a12 * t1y + a22 * t1z
        pex = a00 * ex + a01 * ey + a02 * ez
        pey = a01 * ex + a11 * ey + a12 * ez
        pez = a02 * ex + a12 * ey + a22 * ez
        ll = lk * lk
        d00 = inertia[k] + ll * (t0x * p0x + t0y * p0y + t0z * p0z)
        d01 = ll * (t0x * p1x + t0y * p1y + t0z * p1z)
        d11 = inertia[k] + ll * (t1x * p1x + t1y * p1y + t1z * p1z)
        # q = ms g_vec + l^2 w2 A e - l b + l f + tau x e
        fx = wd[k, 3] if dragged else 0.0
        fy = wd[k, 4] if dragged else 0.0
        qx = ll * w2 * pex - lk * b0 + lk * fx
        qy = ll * w2 * pey - lk * b1 + lk * fy
        qz = -ms[k] * g + ll * w2 * pez - lk * b2
        if damped:
            tx = -c[k] * wd[k, 0]
            ty = -c[k] * wd[k, 1]
            tz = -c[k] * wd[k, 2]
            if k > 0:
                tx += c[k] * wd[k - 1, 0]
                ty += c[k] * wd[k - 1, 1]
                tz += c[k] * wd[k - 1, 2]
            if k + 1 < n:
                tx += c[k + 1] * (wd[k + 1, 0] - wd[k, 0])
                ty += c[k + 1] * (wd[k + 1, 1] - wd[k, 1])
                tz += c[k + 1] * (wd[k + 1, 2] - wd[k, 2])
            qx += ty * ez - tz * ey
            qy += tz * ex - tx * ez
            qz += tx * ey - ty * ex
        r0 = t0x * qx + t0y * qy + t0z * qz
        r1 = t1x * qx + t1y * qy + t1z * qz
        det = d00 * d11 - d01 * d01
        i00 = d11 / det
        i01 = -d01 / det
        i11 = d00 / det
        eta0 = i00 * r0 + i01 * r1
        eta1 = i01 * r0 + i11 * r1
        # w = ms T + l A T (columns w0, w1)
        w0x = ms[k] * t0x + lk * p0x
        w0y = ms[k] * t0y + lk * p0y
        w0z = ms[k] * t0z + lk * p0z
        w1x = ms[k] * t1x + lk * p1x
        w1y = ms[k] * t1y + lk * p1y
        w1z = ms[k] * t1z + lk * p1z
        # G = D^-1 w^T
        g0x = i00 * w0x + i01 * w1x
        g0y = i00 * w0y + i01 * w1y
        g0z = i00 * w0z + i01 * w1z
        g1x = i01 * w0x + i11 * w1x
        g1y = i01 * w0y + i11 * w1y
        g1z = i01 * w0z + i11 * w1z
        # b_k = w eta - w2 (ms e + l A e) + b - mu g_vec - f
        b0 = w0x * eta0 + w1x * eta1 - w2 * (ms[k] * ex + lk * pex) + b0 - fx
        b1 = w0y * eta0 + w1y * eta1 - w2 * (ms[k] * ey + lk * pey) + b1 - fy
        b2 = w0z * eta0 + w1z * eta1 - w2 * (ms[k] * ez + lk * pez) + b2 + mu[k] * g
        # A_k = mu 1 + A - w G
        a00 = mu[k] + a00 - (w0x * g0x + w1x * g1x)
        a01 = a01 - (w0x * g0y + w1x * g1y)
        a02 = a02 - (w0x * g0z + w1x * g1z)
        a11 = mu[k] + a11 - (w0y * g0y + w1y * g1y)
        a12 = a12 - (w0y * g0z + w1y * g1z)
        a22 = mu[k] + a22 - (w0z * g0z + w1z * g1z)
        wk[k, 0] = g0x
        wk[k, 1] = g0y
        wk[k, 2] = g0z
        wk[k, 3] = g1x
        wk[k, 4] = g1y
        wk[k, 5] = g1z
        wk[k, 6] = eta0
        wk[k, 7] = eta1
        if forces:
            wa[k, 0] = a00
            wa[k, 1] = a01
            wa[k, 2] = a02
            wa[k, 3] = a11
            wa[k, 4] = a12
            wa[k, 5] = a22
            wa[k, 6] = b0
            wa[k, 7] = b1
            wa[k, 8] = b2
    ax = xdd
    ay = ydd
    az = 0.0
    for k in range(n):
        xi0 = wk[k, 6] - (wk[k, 0] * ax + wk[k, 1] * ay + wk[k, 2] * az)
        xi1 = wk[k, 7] - (wk[k, 3] * ax + wk[k, 4] * ay + wk[k, 5] * az)
        if forces:
            fx = wa[k, 0] * ax + wa[k, 1] * ay + wa[k, 2] * az + wa[k, 6]
            fy = wa[k, 1] * ax + wa[k, 3] * ay + wa[k, 4] * az + wa[k, 7]
            fz = wa[k, 2] * ax + wa[k, 4] * ay + wa[k, 5] * az + wa[k, 8]
            force[k] = np.sqrt(fx * fx + fy * fy + fz * fz)
        sa = wk[k, 8]
        ca = wk[k, 9]
        sb = wk[k, 10]
        cb = wk[k, 11]
        w2 = cb * cb * da[k] * da[k] + db[k] * db[k]
        oa[k] = (xi0 + 2.0 * sb * da[k] * db[k]) / cb
        ob[k] = xi1 - sb * cb * da[k] * da[k]
        lk = l[k]
        # a_{k+1} = a_k + l (xi0 t_a + xi1 t_b - w2 e)
        ax += lk * (-xi0 * ca + xi1 * sa * sb + w2 * sa * cb)
        ay += lk * (-xi1 * cb + w2 * sb)
        az += lk * (xi0 * sa + xi1 * ca * sb + w2 * ca * cb)


@nb.njit(cache=True)
def rhs_alloc(al, be, da, db, xdd, ydd, xd, yd, mu, ms, inertia, l, g, c, cd):
    n = al.size
    oa = np.empty(n)
    ob = np.empty(n)
    wk, wa, wd = np.zeros((n, NW)), np.zeros((n, 9)), np.zeros((n, 5))
    rhs(al, be, da, db, xdd, ydd, xd, yd, mu, ms, inertia, l, g, c, cd, wk, wa, wd, np.empty(n), oa,
        ob)  # fmt: skip
    return oa, ob


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def _stacked(y, v, acc, vel, par, work, out, forces):
    # rhs on stacked (alpha, beta) states: par = (mu, ms, inertia, l, g, c, cd),
    # work = (wk, wa, wd, force)
    n = y.size // 2
    mu, ms, inertia, l, g, c, cd = par
    wk, wa, wd, f = work
    rhs(y[:n], y[n:], v[:n], v[n:], acc[0], acc[1], vel[0], vel[1], mu, ms, inertia, l, g, c, cd,
        wk, wa, wd, f, out[:n], out[n:], forces)  # fmt: skip


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def rk4(y0, v0, acc, vel, dt, substeps, nout, mu, ms, inertia, l, g, c, cd, rest, w_rest, limit):
    # y = (alpha, beta) stacked (2n), v their rates; acc, vel (samples, 2): the cart's x and
    # y acceleration and velocity at every half step. Statuses as the planar kernels, plus
    # 3: a link reached the angles' singularity (|cos beta| < 1e-6).
    n = y0.size // 2
    y_out, v_out, y, v = start(y0, v0, nout)
    f = np.empty(n)
    work = (np.zeros((n, NW)), np.zeros((n, 9)), np.zeros((n, 5)), f)
    par = (mu, ms, inertia, l, g, c, cd)
    k1, k2, k3, k4, yt, vt, v2, v3 = buffers(2 * n)
    h = dt
    step = 0
    for o in range(1, nout):
        for _ in range(substeps):
            j = 2 * step
            _stacked(y, v, acc[j], vel[j], par, work, k1, True)
            ratio = 0.0
            for i in range(n):
                ratio = max(ratio, f[i] / rest[i])
                if abs(np.cos(y[n + i])) < 1e-6:
                    return y_out[:o], v_out[:o], 3, step, 0.0
            status, w = step_status(h, w_rest, ratio, v, limit)
            if status:
                return y_out[:o], v_out[:o], status, step, w
            stage(y, v, 0.5 * h, v, 0.5 * h, k1, yt, v2)
            _stacked(yt, v2, acc[j + 1], vel[j + 1], par, work, k2, False)
            stage(y, v, 0.5 * h, v2, 0.5 * h, k2, yt, v3)
            _stacked(yt, v3, acc[j + 1], vel[j + 1], par, work, k3, False)
            stage(y, v, h, v3, h, k3, yt, vt)
            _stacked(yt, vt, acc[j + 2], vel[j + 2], par, work, k4, False)
            advance(y, v, h, v2, v3, vt, k1, k2, k3, k4)
            step += 1
        y_out[o] = y
        v_out[o] = v
    return y_out, v_out, 0, step, 0.0
