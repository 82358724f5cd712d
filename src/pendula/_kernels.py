"""Compiled O(n) kernels (internal). numba is imported here only, on first use."""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["sturm_counts", "frf_tridiagonal", "eigenvalues_by_index"]


@cache
def _compiled() -> dict[str, Any]:
    import numba as nb

    @nb.njit(cache=True)
    def count1(d, e2, lam, pivmin):
        count = 0
        q = d[0] - lam
        if abs(q) < pivmin:
            q = -pivmin
        if q < 0:
            count += 1
        for i in range(1, d.size):
            q = d[i] - lam - e2[i - 1] / q
            if abs(q) < pivmin:
                q = -pivmin
            if q < 0:
                count += 1
        return count

    @nb.njit(cache=True, parallel=True)
    def sturm(d, e2, shifts, pivmin):
        out = np.empty(shifts.size, dtype=np.int64)
        for k in nb.prange(shifts.size):
            out[k] = count1(d, e2, shifts[k], pivmin)
        return out

    @nb.njit(cache=True, parallel=True)
    def kth(d, e2, indices, lo, hi, rtol, pivmin):
        # eigenvalue number indices[j] (0-based, ascending) by bisection on Sturm counts in
        # the bracket [lo[j], hi[j]] (count(lo) <= k < count(hi))
        out = np.empty(indices.size)
        for j in nb.prange(indices.size):
            k = indices[j]
            a, b = lo[j], hi[j]
            for _ in range(200):
                mid = 0.5 * (a + b)
                if mid <= a or mid >= b or (b - a) <= rtol * max(abs(a), abs(b)):
                    break
                if count1(d, e2, mid, pivmin) > k:
                    b = mid
                else:
                    a = mid
            out[j] = 0.5 * (a + b)
        return out

    @nb.njit(cache=True, parallel=True)
    def frf(lo, di, up, scale, shift, lengths, idx, nthreads):
        # For every k solve (scale[k] A + shift[k] I) phi = e_1 / l_1, A = tridiag(lo, di, up),
        # and return phi and u = cumsum(l phi) at the indices idx (ascending). Elimination
        # with partial pivoting (as LAPACK ?gtsv) fused with the assembly of each row; work
        # arrays are allocated once per thread. Real scale/shift give real arithmetic.
        n = di.size
        nf = scale.size
        zero = scale[0] * 0
        phi_out = np.empty((nf, idx.size), dtype=scale.dtype)
        u_out = np.empty((nf, idx.size), dtype=scale.dtype)
        nt = min(nthreads, nf)
        for t in nb.prange(nt):
            D = np.empty(n, dtype=scale.dtype)
            DU = np.empty(n, dtype=scale.dtype)
            DU2 = np.empty(n, dtype=scale.dtype)
            B = np.empty(n, dtype=scale.dtype)
            for k in range(t, nf, nt):
                s = scale[k]
                sh = shift[k]
                dcur = s * di[0] + sh
                ducur = s * up[0] if n > 1 else zero
                bcur = zero + 1.0 / lengths[0]
                for i in range(n - 1):
                    dl = s * lo[i]
                    dnext = s * di[i + 1] + sh
                    dunext = s * up[i + 1] if i + 1 < n - 1 else zero
                    # |re| + |im| as LAPACK's zgtsv (CABS1): no square roots
                    if abs(dcur.real) + abs(dcur.imag) >= abs(dl.real) + abs(dl.imag):
                        if dcur == 0:
                            dcur = zero + 1e-300
                        fact = dl / dcur
                        D[i] = dcur
                        DU[i] = ducur
                        DU2[i] = zero
                        B[i] = bcur
                        dcur = dnext - fact * ducur
                        ducur = dunext
                        bcur = -fact * bcur
                    else:
                        fact = dcur / dl
                        D[i] = dl
                        DU[i] = dnext
                        DU2[i] = dunext
                        B[i] = zero
                        dcur = ducur - fact * dnext
                        ducur = -fact * dunext
                        # bcur stays: b_i - fact * b_{i+1} with b_{i+1} = 0
                if dcur == 0:
                    dcur = zero + 1e-300
                D[n - 1] = dcur
                B[n - 1] = bcur / dcur
                if n > 1:
                    B[n - 2] = (B[n - 2] - DU[n - 2] * B[n - 1]) / D[n - 2]
                for i in range(n - 3, -1, -1):
                    B[i] = (B[i] - DU[i] * B[i + 1] - DU2[i] * B[i + 2]) / D[i]
                acc = zero
                j = 0
                for i in range(n):
                    acc += lengths[i] * B[i]
                    while j < idx.size and idx[j] == i:
                        phi_out[k, j] = B[i]
                        u_out[k, j] = acc
                        j += 1
        return phi_out, u_out

    return {"sturm": sturm, "frf": frf, "kth": kth}


def sturm_counts(
    d: NDArray[np.float64], e: NDArray[np.float64], shifts: NDArray[np.float64]
) -> NDArray[np.int64]:
    """Number of eigenvalues of the symmetric tridiagonal ``(d, e)`` below each shift."""
    d = np.ascontiguousarray(d, dtype=float)
    e2 = np.ascontiguousarray(np.asarray(e, dtype=float) ** 2)
    scale = max(float(np.abs(d).max()), float(np.sqrt(e2.max())) if e2.size else 0.0, 1e-300)
    pivmin = np.finfo(float).tiny * max(1.0, scale * scale)
    shifts = np.ascontiguousarray(np.atleast_1d(np.asarray(shifts, dtype=float)))
    return np.asarray(_compiled()["sturm"](d, e2, shifts, pivmin))


def eigenvalues_by_index(
    d: NDArray[np.float64],
    e: NDArray[np.float64],
    indices: NDArray[np.int64],
    brackets: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None,
    rtol: float = 4e-16,
) -> NDArray[np.float64]:
    """Eigenvalues number ``indices`` (0-based, ascending) of the symmetric tridiagonal
    ``(d, e)`` by bisection on Sturm counts: O(n) per step, no factorisation stored.

    ``brackets`` (lower, upper arrays) must satisfy count(lower) <= k < count(upper); by
    default the Gershgorin interval is used."""
    d = np.ascontiguousarray(d, dtype=float)
    e = np.asarray(e, dtype=float)
    e2 = np.ascontiguousarray(e**2)
    scale = max(float(np.abs(d).max()), 1e-300)
    pivmin = np.finfo(float).tiny * max(1.0, scale * scale)
    idx = np.ascontiguousarray(np.atleast_1d(indices), dtype=np.int64)
    if brackets is None:
        ae = np.abs(e)
        rad = np.concatenate(([0.0], ae)) + np.concatenate((ae, [0.0]))
        lo, hi = float((d - rad).min()), float((d + rad).max())
        span = max(hi - lo, 1e-300)
        lo_arr = np.full(idx.size, lo - 1e-3 * span)
        hi_arr = np.full(idx.size, hi + 1e-3 * span)
    else:
        lo_arr = np.ascontiguousarray(brackets[0], dtype=float)
        hi_arr = np.ascontiguousarray(brackets[1], dtype=float)
    return np.asarray(_compiled()["kth"](d, e2, idx, lo_arr, hi_arr, rtol, pivmin))


def _threads() -> int:
    import numba

    return int(numba.get_num_threads())


def frf_tridiagonal(
    lower: NDArray[np.float64],
    diag: NDArray[np.float64],
    upper: NDArray[np.float64],
    c0: float,
    c1: float,
    omegas: NDArray[np.float64],
    lengths: NDArray[np.float64],
    idx: NDArray[np.int64],
) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
    """Angles and offsets per unit cart acceleration at the masses ``idx`` (0-based,
    ascending), for ``A = tridiag(lower, diag, upper)`` and damping ``c0 I + c1 A``."""
    f = _compiled()["frf"]
    w = np.ascontiguousarray(omegas, dtype=float)
    if c0 == 0 and c1 == 0:
        scale = np.ones_like(w)
        shift = -(w**2)
    else:
        scale = 1.0 + 1j * w * float(c1)
        shift = 1j * w * float(c0) - w**2
    args = [np.ascontiguousarray(a, dtype=float) for a in (lower, diag, upper)]
    phi, u = f(
        *args,
        scale,
        shift,
        np.ascontiguousarray(lengths, dtype=float),
        np.ascontiguousarray(idx, dtype=np.int64),
        _threads(),
    )
    return np.asarray(phi, dtype=complex), np.asarray(u, dtype=complex)
