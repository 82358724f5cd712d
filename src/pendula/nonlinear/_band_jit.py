"""numba kernels of the banded LU with partial pivoting (internal; loaded on first use).

The unblocked algorithm of LAPACK's ``dgbtf2``/``dgbtrs`` on the same band storage
(``A[i, j] = ab[2 kl + i - j, j]``, Fortran order so that a column's band is contiguous),
single-threaded: a threaded BLAS on a loaded machine spends more time waiting than
computing on matrices this narrow. ``O(P kl^2)`` to factorise, ``O(P kl)`` per solve.
"""

import numpy as np

from ..core._numba import load_numba

nb = load_numba()

__all__ = ["band_storage", "gbtrf", "gbtrs", "extents"]


@nb.njit(cache=True)
def band_storage(blocks, width, kl):
    # the band storage (3 kl + 1, P), Fortran order, of the block-banded matrix whose block
    # (i, i + o) is blocks[i, o + width] (n, 2 width + 1, B, B)
    n, nb_, B, _ = blocks.shape
    P = n * B
    abT = np.zeros((P, 3 * kl + 1))  # row c of abT is column c of the band storage
    for i in range(n):
        for oi in range(nb_):
            j = i + oi - width
            if j < 0 or j >= n:
                continue
            for a in range(B):
                r = i * B + a
                for b in range(B):
                    c = j * B + b
                    abT[c, 2 * kl + r - c] = blocks[i, oi, a, b]
    return abT.T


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
def extents(lu, kl, floor):
    # flush the factors' entries below ``floor`` (the rounding noise of entries that are
    # zero in exact arithmetic) and return, for each column, the first row of U's part and
    # the last row of L's part that hold a nonzero: the solves read only those
    P = lu.shape[1]
    kv = 2 * kl
    top = np.empty(P, dtype=np.int64)
    bottom = np.empty(P, dtype=np.int64)
    for j in range(P):
        for r in range(kv + kl + 1):
            if abs(lu[r, j]) < floor:
                lu[r, j] = 0.0
        t = kv
        for r in range(kv):
            if lu[r, j] != 0.0:
                t = r
                break
        top[j] = t
        b = kv
        for r in range(kv + kl, kv, -1):
            if lu[r, j] != 0.0:
                b = r
                break
        bottom[j] = b
    return top, bottom


@nb.njit(cache=True)
def gbtrs(lu, kl, ipiv, top, bottom, b):
    # solves in place for every row of b (k, P): each right-hand side contiguous, both
    # substitutions run down the factors' columns (contiguous in Fortran order) within
    # their nonzero extents, so the inner loops are plain axpys over what is stored
    P = lu.shape[1]
    kv = 2 * kl
    for col in range(b.shape[0]):
        x = b[col]
        for j in range(P - 1):
            p = ipiv[j]
            if p != j:
                tmp = x[p]
                x[p] = x[j]
                x[j] = tmp
            xj = x[j]
            if xj != 0.0:
                for t in range(1, bottom[j] - kv + 1):
                    x[j + t] -= lu[kv + t, j] * xj
        for j in range(P - 1, -1, -1):
            xj = x[j] / lu[kv, j]
            x[j] = xj
            if xj != 0.0:
                for r in range(j - kv + top[j], j):
                    x[r] -= lu[kv + r - j, j] * xj
