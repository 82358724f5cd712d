"""Compiled kernels of the Monte Carlo tolerance analysis and of the disorder transfer
matrices (internal); numba is imported on first use.

All work on the beaded string (PHYSICS.md): bead masses ``m_i`` (payload in the last) and
springs ``k_i = g S_i / l_i`` hung from the cart. Eliminating ``K_u - w^2 m`` from the
payload up gives the pivots ``den_i = k_i + E_i``, ``E_i = -w^2 m_i + k_{i+1} s_{i+1}``,
``s_i = E_i / den_i``, and the ratios ``r_i = k_i / den_i = X_i / X_{i-1}`` of the absolute
positions (:mod:`pendula.frequency._string`): the payload moves as ``prod r_i`` per unit
cart motion, and the number of negative pivots is the Sturm count (modes below ``w``),
because the pivots are those of the bottom-up LDL^T factorisation of ``K_u - w^2 M``.
"""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...core._numba import load_numba

__all__ = ["payload_levels", "eigenvalue_by_index", "lyapunov_string"]

_EPS = 2.220446049250313e-16
_LN10 = 2.302585092994046


@cache
def _compiled() -> dict[str, Any]:
    nb = load_numba()

    @nb.njit(cache=True, parallel=True)
    def levels(k, m, c, w, damped):  # pragma: no cover - compiled
        ns, n = k.shape
        nf = w.size
        db = np.empty((ns, nf))
        counts = np.zeros((ns, nf), dtype=np.int64)
        for s in nb.prange(ns):
            for f in range(nf):
                w2 = w[f] * w[f]
                if damped:
                    iw = 1j * w[f]
                    ks = 0.0 + 0j
                    snx = 0.0 + 0j
                    prod = 1.0 + 0j
                    logs = 0.0
                    for i in range(n - 1, -1, -1):
                        kt = k[s, i] + 0j
                        E = -w2 * m[s, i] + iw * c[i] + ks * snx
                        den = kt + E
                        if den == 0:
                            den = (abs(kt) + abs(E)) * _EPS + 0j
                        prod *= kt / den
                        snx = E / den
                        ks = kt
                        a = abs(prod)
                        if a < 1e-150 or a > 1e150:
                            logs += np.log(a)
                            prod = prod / a
                    db[s, f] = 20.0 * (logs + np.log(abs(prod))) / _LN10
                else:
                    ks = 0.0
                    snx = 0.0
                    prod = 1.0
                    logs = 0.0
                    neg = 0
                    for i in range(n - 1, -1, -1):
                        kt = k[s, i]
                        E = -w2 * m[s, i] + ks * snx
                        den = kt + E
                        if den == 0:
                            den = (abs(kt) + abs(E)) * _EPS
                        if den < 0:
                            neg += 1
                        prod *= kt / den
                        snx = E / den
                        ks = kt
                        a = abs(prod)
                        if a < 1e-150 or a > 1e150:
                            logs += np.log(a)
                            prod = prod / a
                    db[s, f] = 20.0 * (logs + np.log(abs(prod))) / _LN10
                    counts[s, f] = neg
        return db, counts

    @nb.njit(cache=True)
    def count(k, m, s, lam):  # pragma: no cover - compiled
        n = k.shape[1]
        ks = 0.0
        snx = 0.0
        neg = 0
        for i in range(n - 1, -1, -1):
            kt = k[s, i]
            E = -lam * m[s, i] + ks * snx
            den = kt + E
            if den == 0:
                den = (abs(kt) + abs(E)) * _EPS
            if den < 0:
                neg += 1
            snx = E / den
            ks = kt
        return neg

    @nb.njit(cache=True, parallel=True)
    def by_index(k, m, j, hi):  # pragma: no cover - compiled
        # eigenvalue number j (0-based, w^2) of every sample by bisection on Sturm counts
        ns = k.shape[0]
        out = np.empty(ns)
        for s in nb.prange(ns):
            a = 0.0
            b = hi
            for _ in range(200):
                mid = 0.5 * (a + b)
                if mid <= a or mid >= b:
                    break
                if count(k, m, s, mid) > j:
                    b = mid
                else:
                    a = mid
            out[s] = 0.5 * (a + b)
        return out

    @nb.njit(cache=True, parallel=True)
    def lyap(A, B, C, w2, start):  # pragma: no cover - compiled
        # u_{i+1} = (A_i - w^2 B_i) u_i - C_i u_{i-1}; growth rate of |(u_i, u_{i-1})| per
        # step between step ``start`` and the end, renormalising as it goes
        n = A.size
        nf = w2.size
        out = np.empty(nf)
        for f in nb.prange(nf):
            x = w2[f]
            a = 0.0
            b = 1.0
            logs = 0.0
            ref = 0.0
            for i in range(n):
                cnew = (A[i] - x * B[i]) * b - C[i] * a
                a = b
                b = cnew
                t = abs(b)
                if t > 1e100:
                    a *= 1e-100
                    b *= 1e-100
                    logs += 100.0 * _LN10
                elif t < 1e-100 and abs(a) < 1e-100:
                    a *= 1e100
                    b *= 1e100
                    logs -= 100.0 * _LN10
                if i + 1 == start:
                    ref = logs + 0.5 * np.log(a * a + b * b)
            out[f] = (logs + 0.5 * np.log(a * a + b * b) - ref) / (n - start)
        return out

    return {"levels": levels, "by_index": by_index, "lyap": lyap}


def _c(a: Any) -> NDArray[np.float64]:
    return np.ascontiguousarray(a, dtype=float)


def payload_levels(
    springs: NDArray[np.float64],
    beads: NDArray[np.float64],
    drag: NDArray[np.float64] | None,
    omegas: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Payload motion per unit cart motion, dB, shape (sample, frequency), for strings
    ``springs``, ``beads`` of shape (sample, n); and the Sturm counts at each frequency
    (undamped only, else zeros)."""
    n = springs.shape[1]
    damped = drag is not None and bool(np.any(drag))
    c = _c(drag) if damped else np.zeros(n)
    db, counts = _compiled()["levels"](_c(springs), _c(beads), c, _c(omegas), damped)
    return np.asarray(db), np.asarray(counts)


def eigenvalue_by_index(
    springs: NDArray[np.float64], beads: NDArray[np.float64], index: int
) -> NDArray[np.float64]:
    """Natural frequency number ``index`` (0-based), rad/s, of every sample's string."""
    k = _c(springs)
    m = _c(beads)
    knext = np.concatenate((k[:, 1:], np.zeros((k.shape[0], 1))), axis=1)
    hi = float(np.max(2.0 * (k + knext) / m)) * 1.01  # Gershgorin bound on w^2
    lam = _compiled()["by_index"](k, m, int(index), hi)
    return np.sqrt(np.asarray(lam))


def lyapunov_string(
    springs: NDArray[np.float64],
    beads: NDArray[np.float64],
    omegas: NDArray[np.float64],
    discard: float = 0.5,
) -> NDArray[np.float64]:
    """Lyapunov exponent per link of the string's transfer-matrix product (nepers per link)
    at each frequency, from the growth after the first ``discard`` fraction of links."""
    k = _c(springs)
    m = _c(beads)
    # bead i: k_{i+1} (u_{i+1} - u_i) - k_i (u_i - u_{i-1}) = -w^2 m_i u_i
    A = (k[:-1] + k[1:]) / k[1:]
    B = m[:-1] / k[1:]
    C = k[:-1] / k[1:]
    start = int(discard * A.size)
    out = _compiled()["lyap"](A, B, C, _c(omegas) ** 2, start)
    return np.asarray(out)
