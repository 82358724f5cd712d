"""Compiled O(n) kernel of the frequency response (internal); numba is imported on first use.

The eigenvalue and Sturm-count kernels are in :mod:`pendula.spectrum.eigvals`."""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core._numba import load_numba, threads

__all__ = ["frf_tridiagonal"]


@cache
def _compiled() -> dict[str, Any]:
    nb = load_numba()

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

    return {"frf": frf}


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
        threads(),
    )
    return np.asarray(phi, dtype=complex), np.asarray(u, dtype=complex)
