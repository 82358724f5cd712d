"""numba kernel of the average-acceleration Newmark scheme on a banded system (internal).

``m u'' + C u' + K u = m x'' + c_drag x'`` with ``m`` diagonal and ``C``, ``K`` symmetric
banded (lower storage ``B[k, j] = A[j + k, j]``), ``beta = 1/4``, ``gamma = 1/2``, solved
for the new accelerations: the effective mass ``m + C h/2 + K h^2/4`` is factored once
(banded Cholesky, lower storage), so each step is two banded products and one banded
solve, O(n), and no term is divided by ``h^2`` (round-off stays at ~1e-13 per step even
for ``w h ~ 1e-4``).
"""

import numpy as np

from ..core._numba import load_numba

nb = load_numba()

__all__ = ["newmark_block"]


@nb.njit(cache=True, fastmath=True, error_model="numpy")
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


@nb.njit(cache=True, fastmath=True, error_model="numpy")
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


@nb.njit(cache=True, fastmath=True, error_model="numpy")
def newmark_block(u, v, a, m, K, C, L, cdrag, acc, vel, h, sub, U, V):
    # Advance (u, v, a) in place by U.shape[0] * sub steps of h, storing u, v after every
    # sub steps. acc[s], vel[s] are the cart's acceleration and velocity at inner step s
    # (s = 0 is the start of the block). Acceleration form (no 1/h^2 cancellation):
    # (m + C h/2 + K h^2/4) a' = f' - C (v + a h/2) - K (u + h v + a h^2/4).
    n = u.size
    w = np.empty(n)
    r = np.empty(n)
    q = np.empty(n)
    an = np.empty(n)
    hh = h * h / 4
    s = 0
    for o in range(U.shape[0]):
        for _ in range(sub):
            s += 1
            for i in range(n):
                w[i] = v[i] + 0.5 * h * a[i]
            _symv(C, w, r)
            for i in range(n):
                w[i] = u[i] + h * v[i] + hh * a[i]
            _symv(K, w, q)
            for i in range(n):
                r[i] = m[i] * acc[s] + cdrag[i] * vel[s] - r[i] - q[i]
            _cho_solve(L, r, an)
            for i in range(n):
                u[i] += h * v[i] + hh * (a[i] + an[i])
                v[i] += 0.5 * h * (a[i] + an[i])
                a[i] = an[i]
        U[o] = u
        V[o] = v
