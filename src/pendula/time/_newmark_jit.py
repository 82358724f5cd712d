"""numba kernel of the average-acceleration Newmark scheme on a banded system (internal).

``m u'' + C u' + K u = m x'' + c_drag x'`` with ``m`` diagonal and ``C``, ``K`` symmetric
banded (lower storage ``B[k, j] = A[j + k, j]``); the effective stiffness
``K + C gamma / (beta h) + m / (beta h^2)`` is factored once (banded Cholesky, lower storage),
so each step is one banded product and one banded solve, O(n).
"""

import numpy as np

from ..core._numba import load_numba

nb = load_numba()

__all__ = ["newmark_block"]


@nb.njit(cache=True)
def _symv(B, x, out):
    bw = B.shape[0] - 1
    n = x.size
    for i in range(n):
        out[i] = B[0, i] * x[i]
    for k in range(1, bw + 1):
        for j in range(n - k):
            b = B[k, j]
            out[j + k] += b * x[j]
            out[j] += b * x[j + k]


@nb.njit(cache=True)
def _cho_solve(L, b, x):
    bw = L.shape[0] - 1
    n = b.size
    for i in range(n):
        s = b[i]
        for k in range(1, min(bw, i) + 1):
            s -= L[k, i - k] * x[i - k]
        x[i] = s / L[0, i]
    for i in range(n - 1, -1, -1):
        s = x[i]
        for k in range(1, min(bw, n - 1 - i) + 1):
            s -= L[k, i] * x[i + k]
        x[i] = s / L[0, i]


@nb.njit(cache=True)
def newmark_block(u, v, a, m, C, L, cdrag, acc, vel, h, sub, U, V):
    # Advance (u, v, a) in place by U.shape[0] * sub steps of h, storing u, v after every
    # sub steps. acc[s], vel[s] are the cart's acceleration and velocity at inner step s
    # (s = 0 is the start of the block).
    beta, gamma = 0.25, 0.5
    c1, c2, c3 = 1 / (beta * h * h), 1 / (beta * h), 1 / (2 * beta) - 1
    d1, d2, d3 = gamma / (beta * h), gamma / beta - 1, h * (gamma / (2 * beta) - 1)
    n = u.size
    w = np.empty(n)
    r = np.empty(n)
    un = np.empty(n)
    s = 0
    for o in range(U.shape[0]):
        for _ in range(sub):
            s += 1
            for i in range(n):
                w[i] = d1 * u[i] + d2 * v[i] + d3 * a[i]
            _symv(C, w, r)
            for i in range(n):
                r[i] += m[i] * (acc[s] + c1 * u[i] + c2 * v[i] + c3 * a[i]) + cdrag[i] * vel[s]
            _cho_solve(L, r, un)
            for i in range(n):
                an = c1 * (un[i] - u[i]) - c2 * v[i] - c3 * a[i]
                v[i] += h * ((1 - gamma) * a[i] + gamma * an)
                u[i] = un[i]
                a[i] = an
        U[o] = u
        V[o] = v
