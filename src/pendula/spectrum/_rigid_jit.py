"""numba kernels of :mod:`pendula.spectrum._rigid` (internal; imported on first use).

The pencil ``K_u - lambda M_u`` of a chain with rigid-body links is the beaded string of
node masses ``b`` and springs ``kappa_j = k_j + lambda e_j``; its ``UDU^T`` pivots from
the payload up are the string's continued fraction (no ``k_i + k_{i+1}`` is formed):

    E_i = -lambda b_i + kappa_{i+1} s_{i+1},  p_i = kappa_i + E_i,  s_i = E_i / p_i,

and the number of negative pivots is the number of eigenvalues below ``lambda``
(``M_u`` is positive definite).
"""

import numpy as np

from ..core._numba import load_numba

nb = load_numba()

__all__ = [
    "pencil_count",
    "pencil_counts",
    "pencil_counts_serial",
    "pencil_bisect",
    "pencil_bisect_serial",
]

_jit = nb.njit(cache=True, error_model="numpy")
_pjit = nb.njit(cache=True, parallel=True, error_model="numpy")
_TINY = 1e-300


@_jit
def pencil_count(k, e, b, lam):  # pragma: no cover - compiled
    n = k.size
    cnt = 0
    s_nx = 0.0
    kap_nx = 0.0
    for i in range(n - 1, -1, -1):
        kap = k[i] + lam * e[i]
        E = -lam * b[i] + kap_nx * s_nx
        p = kap + E
        if p == 0.0:
            p = -_TINY
        if p < 0.0:
            cnt += 1
        s_nx = E / p
        kap_nx = kap
    return cnt


@_pjit
def pencil_counts(k, e, b, lams):  # pragma: no cover - compiled
    out = np.empty(lams.size, dtype=np.int64)
    for j in nb.prange(lams.size):
        out[j] = pencil_count(k, e, b, lams[j])
    return out


@_jit
def pencil_counts_serial(k, e, b, lams):  # pragma: no cover - compiled
    out = np.empty(lams.size, dtype=np.int64)
    for j in range(lams.size):
        out[j] = pencil_count(k, e, b, lams[j])
    return out


@_pjit
def pencil_bisect(k, e, b, idx, lo, hi, rtol, maxit):  # pragma: no cover - compiled
    out = np.empty(idx.size)
    for j in nb.prange(idx.size):
        out[j] = bisect_one(k, e, b, idx[j], lo[j], hi[j], rtol, maxit)
    return out


@_jit
def pencil_bisect_serial(k, e, b, idx, lo, hi, rtol, maxit):  # pragma: no cover - compiled
    out = np.empty(idx.size)
    for j in range(idx.size):
        out[j] = bisect_one(k, e, b, idx[j], lo[j], hi[j], rtol, maxit)
    return out


@_jit
def bisect_one(k, e, b, target, a, z, rtol, maxit):  # pragma: no cover - compiled
    # eigenvalue number target (0-based) in [a, z] with count(a) <= target < count(z)
    for _ in range(maxit):
        if z - a <= rtol * z:
            break
        if a > 0.0 and z > 4.0 * a:
            mid = np.sqrt(a) * np.sqrt(z)  # over decades: halve the logarithm
        elif a == 0.0:
            mid = z * 0.0625
        else:
            mid = 0.5 * (a + z)
        if mid <= a or mid >= z:
            break
        if pencil_count(k, e, b, mid) > target:
            z = mid
        else:
            a = mid
    return 0.5 * (a + z)
