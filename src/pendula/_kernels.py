"""Compiled O(n) kernels (internal). numba is imported here only, on first use."""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["sturm_counts", "tridiag_solve_many"]


@cache
def _compiled() -> dict[str, Any]:
    import numba as nb

    @nb.njit(cache=True, parallel=True)
    def sturm(d, e2, shifts, pivmin):
        out = np.empty(shifts.size, dtype=np.int64)
        n = d.size
        for k in nb.prange(shifts.size):
            lam = shifts[k]
            count = 0
            q = d[0] - lam
            if abs(q) < pivmin:
                q = -pivmin
            if q < 0:
                count += 1
            for i in range(1, n):
                q = d[i] - lam - e2[i - 1] / q
                if abs(q) < pivmin:
                    q = -pivmin
                if q < 0:
                    count += 1
            out[k] = count
        return out

    @nb.njit(cache=True, parallel=True)
    def gtsv_many(lower, diag, upper, rhs):
        # Solve (for every row k) the tridiagonal system with sub/diag/super
        # lower[k], diag[k], upper[k] and right-hand side rhs[k], with partial pivoting
        # (the algorithm of LAPACK's ?gtsv).
        nf, n = diag.shape
        out = np.empty_like(rhs)
        for k in nb.prange(nf):
            dl = lower[k].copy()
            d = diag[k].copy()
            du = upper[k].copy()
            du2 = np.zeros(n, dtype=d.dtype)
            b = rhs[k].copy()
            for i in range(n - 1):
                if abs(d[i]) >= abs(dl[i]):
                    if d[i] == 0:
                        d[i] = 1e-300
                    fact = dl[i] / d[i]
                    d[i + 1] -= fact * du[i]
                    b[i + 1] -= fact * b[i]
                    dl[i] = 0
                else:
                    fact = d[i] / dl[i]
                    d[i] = dl[i]
                    temp = d[i + 1]
                    d[i + 1] = du[i] - fact * temp
                    if i < n - 2:
                        du2[i] = du[i + 1]
                        du[i + 1] = -fact * du2[i]
                    du[i] = temp
                    temp2 = b[i]
                    b[i] = b[i + 1]
                    b[i + 1] = temp2 - fact * b[i + 1]
            if d[n - 1] == 0:
                d[n - 1] = 1e-300
            b[n - 1] /= d[n - 1]
            if n > 1:
                b[n - 2] = (b[n - 2] - du[n - 2] * b[n - 1]) / d[n - 2]
            for i in range(n - 3, -1, -1):
                b[i] = (b[i] - du[i] * b[i + 1] - du2[i] * b[i + 2]) / d[i]
            out[k] = b
        return out

    return {"sturm": sturm, "gtsv_many": gtsv_many}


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


def tridiag_solve_many(
    lower: NDArray[Any], diag: NDArray[Any], upper: NDArray[Any], rhs: NDArray[Any]
) -> NDArray[Any]:
    """Solve many tridiagonal systems at once (one per row), with partial pivoting.

    Arrays have shape (nsys, n) (``lower`` and ``upper`` of length n-1 padded to n); the
    dtype is that of the inputs (float or complex).
    """
    dtype = np.result_type(lower, diag, upper, rhs)
    args = [np.ascontiguousarray(a, dtype=dtype) for a in (lower, diag, upper, rhs)]
    return np.asarray(_compiled()["gtsv_many"](*args))
