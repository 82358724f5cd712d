"""numba kernels of the banded LU with partial pivoting (internal; loaded on first use).

The unblocked algorithm of LAPACK's ``dgbtf2``/``dgbtrs`` on the same band storage
(``A[i, j] = ab[2 kl + i - j, j]``, Fortran order so that a column's band is contiguous),
single-threaded: a threaded BLAS on a loaded machine spends more time waiting than
computing on matrices this narrow. ``O(P kl^2)`` to factorise, ``O(P kl)`` per solve.
"""

import numpy as np

from ..core._numba import load_numba

nb = load_numba()

__all__ = ["gbtrf", "gbtrs"]


@nb.njit(cache=True)
def gbtrf(ab, kl):
    # in place; returns (pivots, singular)
    P = ab.shape[1]
    kv = 2 * kl
    ipiv = np.empty(P, dtype=np.int64)
    singular = False
    ju = 0
    for j in range(P):
        km = min(kl, P - 1 - j)
        jp = 0
        best = abs(ab[kv, j])
        for t in range(1, km + 1):
            a = abs(ab[kv + t, j])
            if a > best:
                best = a
                jp = t
        ipiv[j] = j + jp
        if best == 0.0:
            singular = True
            continue
        ju = max(ju, min(j + kl + jp, P - 1))
        if jp != 0:
            for c in range(j, ju + 1):
                r1 = kv + j + jp - c
                r0 = kv + j - c
                tmp = ab[r1, c]
                ab[r1, c] = ab[r0, c]
                ab[r0, c] = tmp
        if km > 0:
            inv = 1.0 / ab[kv, j]
            for t in range(1, km + 1):
                ab[kv + t, j] *= inv
            for c in range(j + 1, ju + 1):
                u = ab[kv + j - c, c]
                if u != 0.0:
                    base = kv + j - c
                    for t in range(1, km + 1):
                        ab[base + t, c] -= ab[kv + t, j] * u
    return ipiv, singular


@nb.njit(cache=True)
def gbtrs(lu, kl, ipiv, b):
    # solves in place for every column of b (P, k)
    P = lu.shape[1]
    kv = 2 * kl
    for col in range(b.shape[1]):
        for j in range(P - 1):
            km = min(kl, P - 1 - j)
            p = ipiv[j]
            if p != j:
                tmp = b[p, col]
                b[p, col] = b[j, col]
                b[j, col] = tmp
            bj = b[j, col]
            if bj != 0.0:
                for t in range(1, km + 1):
                    b[j + t, col] -= lu[kv + t, j] * bj
        for i in range(P - 1, -1, -1):
            s = b[i, col]
            for c in range(i + 1, min(i + kv, P - 1) + 1):
                s -= lu[kv + i - c, c] * b[c, col]
            b[i, col] = s / lu[kv, i]
