"""numba kernels of :mod:`pendula.spectrum.shapes` (internal; imported on first use only).

Eigenvectors of a positive definite ``L D L^T`` (``L`` unit lower bidiagonal with
sub-diagonal ``l``) at eigenvalues known to full relative accuracy: the twisted
factorisation (Dhillon & Parlett, Linear Algebra Appl. 387, 2004; LAPACK's ``dlar1v``),
O(n) per vector, and shifted inverse iteration for clusters.
"""

import numpy as np

from ..core._numba import load_numba

nb = load_numba()

__all__ = ["twisted_vectors", "cluster_vectors"]

_jit = nb.njit(cache=True, error_model="numpy")
_pjit = nb.njit(cache=True, parallel=True, error_model="numpy")


@_jit
def _guard(q, pivmin):
    return q if abs(q) >= pivmin else -pivmin


@_jit
def _ratio(a, b):
    # a / b, with the limit 1 for inf / inf (after a pivot of -pivmin)
    t = a / b
    return t if t == t else 1.0


@_jit
def _normalise(x):
    big = np.max(np.abs(x))
    if not (big > 0 and np.isfinite(big)):
        return False
    x /= big
    x /= np.sqrt(np.sum(x * x))
    return True


@_jit
def _twisted(D, l, lam, pivmin, z):
    n = D.size
    lp = np.empty(n)
    um = np.empty(n)
    s = np.empty(n)
    p = np.empty(n)
    # stationary qd, top down: L D L^T - lam I = L+ D+ L+^T
    s[0] = -lam
    for i in range(n - 1):
        dp = _guard(D[i] + s[i], pivmin)
        lp[i] = D[i] * l[i] / dp
        s[i + 1] = D[i] * l[i] * l[i] * _ratio(s[i], dp) - lam
    # progressive qd, bottom up: L D L^T - lam I = U- D- U-^T
    p[n - 1] = D[n - 1] - lam
    for i in range(n - 2, -1, -1):
        dm = _guard(D[i] * l[i] * l[i] + p[i + 1], pivmin)
        um[i] = l[i] * D[i] / dm
        p[i] = D[i] * _ratio(p[i + 1], dm) - lam
    # the twist index: the smallest |gamma_r| = |s_r + p_r + lam|
    r = 0
    best = np.inf
    for i in range(n):
        g = abs(s[i] + p[i] + lam)
        if g < best:
            best = g
            r = i
    z[r] = 1.0
    for i in range(r - 1, -1, -1):
        z[i] = -lp[i] * z[i + 1]
    for i in range(r, n - 1):
        z[i + 1] = -um[i] * z[i]
    _normalise(z)


@_pjit
def twisted_vectors(D, l, lam, pivmin):
    m = lam.size
    Z = np.empty((m, D.size))
    for j in nb.prange(m):
        _twisted(D, l, lam[j], pivmin, Z[j])
    return Z


@_jit
def _shifted_solve(D, l, sigma, pivmin, b, x):
    # (L D L^T - sigma I) x = b through L+ D+ L+^T (stationary qd)
    n = D.size
    lp = np.empty(n)
    dp = np.empty(n)
    s = -sigma
    for i in range(n - 1):
        q = _guard(D[i] + s, pivmin)
        dp[i] = q
        lp[i] = D[i] * l[i] / q
        s = D[i] * l[i] * l[i] * _ratio(s, q) - sigma
    dp[n - 1] = _guard(D[n - 1] + s, pivmin)
    w = b.copy()
    for i in range(n - 1):
        w[i + 1] -= lp[i] * w[i]
    for i in range(n):
        w[i] /= dp[i]
    x[n - 1] = w[n - 1]
    for i in range(n - 2, -1, -1):
        x[i] = w[i] - lp[i] * x[i + 1]


@_jit
def _orthogonalise(x, Z, j):
    for _ in range(2):  # twice is enough (Kahan, Parlett)
        for i in range(j):
            x -= np.dot(Z[i], x) * Z[i]


@_jit
def cluster_vectors(D, l, sigma, pivmin, Z, steps):
    # vectors Z (rows, twisted-factorisation starts) of a cluster of close eigenvalues
    # sigma (distinct shifts): inverse iteration, orthogonal to the earlier ones
    c, n = Z.shape
    x = np.empty(n)
    y = np.empty(n)
    for j in range(c):
        x[:] = Z[j]
        for _ in range(steps):
            _orthogonalise(x, Z, j)
            if not _normalise(x):  # the start lay in the span of the earlier ones
                x[:] = np.sin(np.arange(n) * (j + 1.618) + 0.5)
                _orthogonalise(x, Z, j)
                _normalise(x)
            _shifted_solve(D, l, sigma[j], pivmin, x, y)
            if not np.all(np.isfinite(y)):
                break
            x[:] = y
        _orthogonalise(x, Z, j)
        _normalise(x)
        Z[j] = x
