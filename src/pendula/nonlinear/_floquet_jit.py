"""numba kernel of the monodromy matrix of a forced periodic orbit (internal).

The full nonlinear equations (:func:`pendula.time._nonlinear_jit.rhs`, O(n)) and their
variational equations, integrated together over one period with classical RK4. The
Jacobian-vector products are central differences of the right-hand side along each
column (step ``eps`` times the state's size over the column's size): their error is
``O(eps^2)`` relative, ``1e-12`` for ``eps = 1e-6``.
"""

import numpy as np

from ..core._numba import load_numba
from ..time._nonlinear_jit import rhs

nb = load_numba()

__all__ = ["monodromy"]


@nb.njit(cache=True)
def _field(y, t, omega, amp, im, il, l, g, c, cd, work, out):
    # d/dt (phi, dphi) at time t for the cart x = amp cos(omega t)
    n = il.size
    xdd = -amp * omega * omega * np.cos(omega * t)
    xd = -amp * omega * np.sin(omega * t)
    T, sd, piv, cc, rr, P, acc = work
    rhs(y[:n], y[n:], xdd, xd, im, il, l, g, c, cd, T, sd, piv, cc, rr, P, acc)
    out[:n] = y[n:]
    out[n:] = acc


@nb.njit(cache=True)
def _augmented(y, Phi, t, omega, amp, im, il, l, g, c, cd, eps, work, fy, fPhi, yp, fp, fm):
    # the state's rate fy and the variational rates fPhi = J(y) Phi
    _field(y, t, omega, amp, im, il, l, g, c, cd, work, fy)
    m = y.size
    size = 0.0
    for i in range(m):
        size = max(size, abs(y[i]))
    size = max(size, 1.0)
    for k in range(m):
        col = 0.0
        for i in range(m):
            col = max(col, abs(Phi[i, k]))
        if col == 0.0:
            for i in range(m):
                fPhi[i, k] = 0.0
            continue
        h = eps * size / col
        for i in range(m):
            yp[i] = y[i] + h * Phi[i, k]
        _field(yp, t, omega, amp, im, il, l, g, c, cd, work, fp)
        for i in range(m):
            yp[i] = y[i] - h * Phi[i, k]
        _field(yp, t, omega, amp, im, il, l, g, c, cd, work, fm)
        for i in range(m):
            fPhi[i, k] = (fp[i] - fm[i]) / (2.0 * h)


@nb.njit(cache=True)
def monodromy(y0, omega, amp, steps, m_, l, g, c, cd, eps):
    # (y(T), Phi(T)) from y0 = (phi, dphi) over one period T = 2 pi / omega
    n = l.size
    m = 2 * n
    im = 1.0 / m_
    il = 1.0 / l
    work = (np.empty(n), np.zeros(n), np.empty(n), np.zeros(n), np.empty(n), np.empty(n),
            np.empty(n))  # fmt: skip
    y = y0.copy()
    Phi = np.eye(m)
    h = 2.0 * np.pi / omega / steps
    k1 = np.empty(m)
    k2 = np.empty(m)
    k3 = np.empty(m)
    k4 = np.empty(m)
    K1 = np.empty((m, m))
    K2 = np.empty((m, m))
    K3 = np.empty((m, m))
    K4 = np.empty((m, m))
    ys = np.empty(m)
    Ps = np.empty((m, m))
    yp = np.empty(m)
    fp = np.empty(m)
    fm = np.empty(m)
    for s in range(steps):
        t = s * h
        _augmented(y, Phi, t, omega, amp, im, il, l, g, c, cd, eps, work, k1, K1, yp, fp, fm)
        ys[:] = y + 0.5 * h * k1
        Ps[:] = Phi + 0.5 * h * K1
        _augmented(ys, Ps, t + 0.5 * h, omega, amp, im, il, l, g, c, cd, eps, work, k2, K2, yp,
                   fp, fm)  # fmt: skip
        ys[:] = y + 0.5 * h * k2
        Ps[:] = Phi + 0.5 * h * K2
        _augmented(ys, Ps, t + 0.5 * h, omega, amp, im, il, l, g, c, cd, eps, work, k3, K3, yp,
                   fp, fm)  # fmt: skip
        ys[:] = y + h * k3
        Ps[:] = Phi + h * K3
        _augmented(ys, Ps, t + h, omega, amp, im, il, l, g, c, cd, eps, work, k4, K4, yp, fp, fm)
        y += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        Phi += h / 6.0 * (K1 + 2 * K2 + 2 * K3 + K4)
    return y, Phi
