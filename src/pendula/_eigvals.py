"""Eigenvalues of a symmetric tridiagonal matrix by Sturm-safeguarded Laguerre iteration
(internal).

Every eigenvalue is found on its own, so the work is vectorised across eigenvalues (SIMD
lanes of one sweep down the matrix) and split across threads; LAPACK's QR (``dsterf``) is a
sequential recurrence and can use neither. One sweep at a shift ``x`` gives, in O(n) with one
division per row, the LDL^T pivots ``q_i`` of ``T - x I`` and their first two derivatives,
hence

* the Sturm count ``#{lambda < x}`` (the number of negative pivots), and
* ``S1 = sum 1/(x - lambda_k)`` and ``S2 = sum 1/(x - lambda_k)^2`` (the logarithmic
  derivatives of the characteristic polynomial), for Laguerre's step
  ``x - n / (S1 +- sqrt((n - 1)(n S2 - S1^2)))``.

For a polynomial with real roots Laguerre's iteration moves monotonically to the adjacent
root on the chosen side, cubically. A lane looking for eigenvalue ``j`` therefore takes a
Laguerre step only when the Sturm count says that ``lambda_j`` is the adjacent root
(count ``j`` or ``j + 1``) and the step stays inside its bracket; otherwise it bisects. A
multisection pass of Sturm counts gives every eigenvalue a bracket adjacent to it at one end
(Li & Zeng, SIAM J. Sci. Comput. 15, 1994, use Laguerre's iteration the same way).

The accuracy is that of bisection on the same matrix (absolute ``O(eps ||T||)``, often much
better for the small eigenvalues), and every result is checked by its Sturm bracket.
"""

from __future__ import annotations

from functools import cache, cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["tridiagonal_eigenvalues", "sturm_counts", "eigenvalues_by_index"]

# eigenvalues per sweep: SIMD lanes, a runtime size (a constant is unrolled, not vectorised);
# at least 16, or LLVM leaves the loop scalar and the sweep latency-bound
_LANES = 16
_EPS = float(np.finfo(float).eps)


@cache
def _compiled() -> dict[str, Any]:
    import numba as nb

    # error_model="numpy": no zero-division checks in the sweeps, so the lanes vectorise
    # (a zero pivot is replaced by -pivmin before the division anyway).
    jit = nb.njit(cache=True, error_model="numpy")
    pjit = nb.njit(cache=True, parallel=True, error_model="numpy")

    @jit
    def count_sweep(d, e2, x, pivmin, c):
        nl = x.size
        q = np.empty(nl)
        for k in range(nl):
            qk = d[0] - x[k]
            qk = qk if abs(qk) >= pivmin else -pivmin
            q[k] = qk
            c[k] = qk < 0
        for i in range(1, d.size):
            di = d[i]
            ei = e2[i - 1]
            for k in range(nl):
                qk = di - x[k] - ei / q[k]
                qk = qk if abs(qk) >= pivmin else -pivmin
                q[k] = qk
                c[k] += qk < 0

    @pjit
    def counts(d, e2, xs, pivmin, lanes):
        m = xs.size
        out = np.empty(m, dtype=np.int64)
        nblk = (m + lanes - 1) // lanes
        for blk in nb.prange(nblk):
            j0 = blk * lanes
            w = min(m, j0 + lanes) - j0
            x = np.full(lanes, xs[j0])  # idle lanes run along (see laguerre)
            x[:w] = xs[j0 : j0 + w]
            c = np.empty(lanes, dtype=np.int64)
            count_sweep(d, e2, x, pivmin, c)
            out[j0 : j0 + w] = c[:w]
        return out

    @jit
    def laguerre_sweep(d, e2, x, pivmin, c, s1, s2, r, a, b):
        # pivots q_i, a_i = q_i'/q_i, b_i = q_i''/q_i; S1 = sum a_i, S2 = sum a_i^2 - b_i
        nl = x.size
        for k in range(nl):
            qk = d[0] - x[k]
            qk = qk if abs(qk) >= pivmin else -pivmin
            rk = 1.0 / qk
            c[k] = qk < 0
            r[k] = rk
            a[k] = -rk
            b[k] = 0.0
            s1[k] = -rk
            s2[k] = rk * rk
        for i in range(1, d.size):
            di = d[i]
            ei = e2[i - 1]
            for k in range(nl):
                rp = r[k]
                ap = a[k]
                qk = di - x[k] - ei * rp
                qk = qk if abs(qk) >= pivmin else -pivmin
                rk = 1.0 / qk
                ak = (ei * ap * rp - 1.0) * rk
                bk = ei * rp * (b[k] - 2.0 * ap * ap) * rk
                s1[k] += ak
                s2[k] += ak * ak - bk
                c[k] += qk < 0
                r[k] = rk
                a[k] = ak
                b[k] = bk

    @pjit
    def laguerre(d, e2, idx, lo, hi, clo, chi, pivmin, rtol, atol, maxit, lanes, nchunks):
        # eigenvalue idx[s] (0-based) in [lo[s], hi[s]], clo/chi the Sturm counts there.
        # Each chunk of eigenvalues runs `lanes` at a time; a finished lane takes the next.
        m = idx.size
        n = d.size
        out = np.empty(m)
        iters = np.zeros(m, dtype=np.int64)
        for ch in nb.prange(nchunks):
            start = ch * m // nchunks
            stop = (ch + 1) * m // nchunks
            if stop <= start:
                continue
            nl = lanes  # idle lanes run along: fewer than 16 would not vectorise
            slot = np.full(nl, -1, dtype=np.int64)
            x = np.full(nl, lo[start])
            L = np.empty(nl)
            H = np.empty(nl)
            J = np.empty(nl, dtype=np.int64)
            # side: 0/1 if x is below/above lambda_j after a Laguerre step, -1 after bisection
            side = np.empty(nl, dtype=np.int64)
            prev = np.empty(nl)  # the last Laguerre step
            c = np.empty(nl, dtype=np.int64)
            s1 = np.empty(nl)
            s2 = np.empty(nl)
            r = np.empty(nl)
            a = np.empty(nl)
            b = np.empty(nl)
            nxt = start
            active = 0
            for k in range(nl):
                if nxt < stop:
                    slot[k] = nxt
                    nxt += 1
                    active += 1
            while active > 0:
                for k in range(nl):
                    s = slot[k]
                    if s >= 0 and iters[s] == 0:
                        # a new eigenvalue in this lane: start at the end of its bracket that
                        # is adjacent to it, if any (Laguerre then converges monotonically)
                        J[k] = idx[s]
                        L[k] = lo[s]
                        H[k] = hi[s]
                        side[k] = -1
                        prev[k] = np.inf
                        if clo[s] == idx[s]:
                            x[k] = lo[s]
                        elif chi[s] == idx[s] + 1:
                            x[k] = hi[s]
                        else:
                            x[k] = 0.5 * (lo[s] + hi[s])
                laguerre_sweep(d, e2, x, pivmin, c, s1, s2, r, a, b)
                for k in range(nl):
                    s = slot[k]
                    if s < 0:
                        continue
                    iters[s] += 1
                    xk = x[k]
                    j = J[k]
                    ck = c[k]
                    if ck > j:
                        H[k] = min(H[k], xk)
                    else:
                        L[k] = max(L[k], xk)
                    xn = np.nan
                    g = s1[k]
                    disc = (n - 1) * (n * s2[k] - g * g)
                    sq = np.sqrt(disc) if disc > 0 else 0.0
                    if ck == j:  # lambda_j is the adjacent root on the right
                        den = g - sq
                        if den < 0:
                            xn = xk - n / den
                    elif ck == j + 1:  # ... on the left
                        den = g + sq
                        if den > 0:
                            xn = xk - n / den
                    step = abs(xn - xk)
                    tol = rtol * abs(xk) + atol
                    finished = False
                    value = xn
                    here = 1 if ck > j else 0
                    if step <= tol:
                        finished = True
                    elif side[k] >= 0 and side[k] != here:
                        # a Laguerre step crossed lambda_j, which exact arithmetic never does:
                        # x is within rounding of it
                        finished = True
                        value = xk if not np.isfinite(xn) else xn
                    else:
                        # bisect when the step leaves the bracket, or when it is no longer
                        # shrinking fast (Laguerre creeps towards a far dense cluster)
                        if xn > L[k] and xn < H[k] and step <= 0.9 * prev[k]:
                            side[k] = here
                            prev[k] = step
                        else:
                            xn = 0.5 * (L[k] + H[k])
                            side[k] = -1
                            prev[k] = np.inf
                        if H[k] - L[k] <= rtol * max(abs(L[k]), abs(H[k])) + atol:
                            finished = True
                            value = 0.5 * (L[k] + H[k])
                        elif iters[s] >= maxit:
                            finished = True
                            value = xn
                        x[k] = xn
                    if finished:
                        out[s] = min(max(value, L[k]), H[k])
                        if nxt < stop:
                            slot[k] = nxt
                            nxt += 1
                        else:
                            slot[k] = -1
                            active -= 1
        return out, iters

    return {"counts": counts, "laguerre": laguerre}


def _threads() -> int:
    import numba

    return int(numba.get_num_threads())


class _Scaled:
    """``(d, e)`` scaled by a power of two to a unit norm (``S2 ~ 1/(x - lambda)^2`` must
    not overflow; Sturm counts alone need no scaling), with ``e^2`` and the pivot floor."""

    def __init__(self, d: Any, e: Any, rescale: bool = True) -> None:
        d = np.asarray(d, dtype=float)
        e = np.asarray(e, dtype=float)
        if d.ndim != 1 or d.size < 1 or e.shape != (d.size - 1,):
            raise ValueError("a tridiagonal matrix needs d of length n >= 1 and e of length n-1")
        if not (np.all(np.isfinite(d)) and np.all(np.isfinite(e))):
            raise ValueError("the tridiagonal matrix must have finite entries")
        big = max(float(np.abs(d).max()), float(np.abs(e).max()) if e.size else 0.0)
        self.scale = float(2.0 ** np.round(np.log2(big))) if big > 0 and rescale else 1.0
        self.d = np.ascontiguousarray(d / self.scale) if rescale else np.ascontiguousarray(d)
        self.e2 = np.ascontiguousarray((e / self.scale) ** 2)
        self.pivmin = float(np.finfo(float).tiny) * max(1.0, (big / self.scale) ** 2)
        self.n = self.d.size
        self._e = e

    @cached_property
    def _gershgorin(self) -> tuple[float, float]:
        ae = np.abs(self._e) / self.scale
        rad = np.concatenate(([0.0], ae)) + np.concatenate((ae, [0.0]))
        lo, hi = float((self.d - rad).min()), float((self.d + rad).max())
        pad = 4 * _EPS * max(abs(lo), abs(hi)) * self.n + 1e-300
        return lo - pad, hi + pad

    @property
    def glo(self) -> float:
        return self._gershgorin[0]

    @property
    def ghi(self) -> float:
        return self._gershgorin[1]

    def counts(self, xs: Any) -> NDArray[np.int64]:
        """Sturm counts at the (scaled) shifts ``xs``."""
        xs = np.ascontiguousarray(np.atleast_1d(np.asarray(xs, dtype=float)))
        if xs.size == 0:
            return np.zeros(0, dtype=np.int64)
        # a few shifts: one scalar lane each, spread over the threads (latency-bound anyway)
        lanes = _LANES if xs.size >= 2 * _LANES else max(1, -(-xs.size // _threads()))
        return np.asarray(_compiled()["counts"](self.d, self.e2, xs, self.pivmin, lanes))

    def laguerre(
        self,
        idx: NDArray[np.int64],
        lo: NDArray[np.float64],
        hi: NDArray[np.float64],
        clo: NDArray[np.int64],
        chi: NDArray[np.int64],
        rtol: float,
        maxit: int = 128,
    ) -> NDArray[np.float64]:
        """Eigenvalues ``idx`` in the (scaled) brackets ``[lo, hi]`` whose Sturm counts are
        ``clo``, ``chi`` (``-1``: unknown); unscaled on return."""
        m = idx.size
        if m == 0:
            return np.zeros(0)
        nchunks = max(1, min(_threads(), -(-m // 8)))
        lanes = 2 * _LANES if m >= 4 * _LANES * nchunks else _LANES
        atol = 0.01 * _EPS * max(abs(self.glo), abs(self.ghi))
        args = [np.ascontiguousarray(a) for a in (idx, lo, hi, clo, chi)]
        lam, _ = _compiled()["laguerre"](
            self.d, self.e2, *args, self.pivmin, rtol, atol, maxit, lanes, nchunks
        )
        return np.asarray(lam) * self.scale

    def grid(self, lo: float, hi: float, npts: int, from_bottom: bool) -> NDArray[np.float64]:
        t = np.linspace(0.0, 1.0, npts + 2)[1:-1]
        # from the bottom of a spectrum the frequencies, not their squares, are spread evenly
        return lo + (hi - lo) * (t * t if from_bottom else t)

    def brackets(
        self, lo: float, hi: float, clo: int, chi: int, from_bottom: bool, passes: int = 4
    ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """Shifts ``X`` (ascending, ``lo`` to ``hi``) and their Sturm counts ``C``, dense
        enough that most eigenvalues have a bracket ``[X_g, X_g+1]`` adjacent to them."""
        xs = self.grid(lo, hi, chi - clo, from_bottom)
        X, C = _merge(np.array([lo, hi]), np.array([clo, chi]), xs, self.counts(xs))
        for _ in range(passes):
            jumps = np.diff(C)
            width = np.diff(X)
            # with three or more inside, the middle ones are adjacent to neither end
            bad = np.nonzero((jumps >= 3) & (width > 8 * _EPS * np.abs(X[1:])))[0]
            if bad.size == 0:
                break
            k = jumps[bad]
            rep = np.repeat(np.arange(bad.size), k)
            pos = np.arange(rep.size) - np.repeat(np.cumsum(k) - k, k) + 1  # 1..k each
            xs = X[bad][rep] + width[bad][rep] * pos / (k[rep] + 1)
            X, C = _merge(X, C, xs, self.counts(xs))
        return X, C

    def zoom(
        self, first: int, last: int, points: int = 48, rounds: int = 6
    ) -> tuple[float, float, int, int]:
        """A bracket ``[lo, hi]`` with ``count(lo) <= first`` and ``count(hi) >= last``
        holding few other eigenvalues: a few rounds of multisection at each end."""
        lo, clo, hi, chi = self.glo, 0, self.ghi, self.n
        a, b = self.glo, self.ghi
        for _ in range(rounds):  # the lower end: the largest shift with count <= first
            if clo == first and lo > self.glo:
                break
            xs = self.grid(a, b, points, True)
            cs = self.counts(xs)
            ok = np.nonzero(cs <= first)[0]
            if ok.size:
                lo, clo = float(xs[ok[-1]]), int(cs[ok[-1]])
                a = lo
            above = np.nonzero(cs > first)[0]
            b = float(xs[above[0]]) if above.size else b
        a, b = lo, self.ghi
        for _ in range(rounds):  # the upper end: the smallest shift with count >= last
            if last == self.n or chi == last:
                break
            xs = self.grid(a, b, points, True)
            cs = self.counts(xs)
            ok = np.nonzero(cs >= last)[0]
            if ok.size:
                hi, chi = float(xs[ok[0]]), int(cs[ok[0]])
                b = hi
            below = np.nonzero(cs < last)[0]
            a = float(xs[below[-1]]) if below.size else a
        return lo, hi, clo, chi


def _merge(
    X: NDArray[np.float64], C: NDArray[np.int64], xs: NDArray[np.float64], cs: NDArray[np.int64]
) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    X2 = np.concatenate((X, xs))
    C2 = np.concatenate((C, cs))
    order = np.argsort(X2, kind="stable")
    # Sturm counts are monotone in the shift; enforce it against rounding
    return X2[order], np.maximum.accumulate(C2[order])


def sturm_counts(d: Any, e: Any, shifts: Any) -> NDArray[np.int64]:
    """Number of eigenvalues of the symmetric tridiagonal ``(d, e)`` below each shift.

    >>> import numpy as np
    >>> sturm_counts(np.full(5, 2.0), np.full(4, -1.0), [0.0, 0.5, 2.5, 5.0]).tolist()
    [0, 1, 3, 5]
    """
    return _Scaled(d, e, rescale=False).counts(shifts)


def tridiagonal_eigenvalues(
    d: Any,
    e: Any,
    *,
    value_range: tuple[float, float] | None = None,
    index_range: tuple[int, int] | None = None,
    rtol: float = 4 * _EPS,
) -> NDArray[np.float64]:
    """Eigenvalues (ascending) of the symmetric tridiagonal matrix with diagonal ``d`` and
    off-diagonal ``e``: all of them, those in ``[low, high)`` (``value_range``), or those
    with 0-based indices ``first <= i < last`` (``index_range``).

    Examples
    --------
    >>> import numpy as np
    >>> n = 6
    >>> lam = tridiagonal_eigenvalues(np.full(n, 2.0), np.full(n - 1, -1.0))
    >>> exact = 2 - 2 * np.cos(np.arange(1, n + 1) * np.pi / (n + 1))
    >>> bool(np.allclose(lam, exact, rtol=1e-14))
    True
    """
    t = _Scaled(d, e)
    n = t.n
    from_bottom = True
    if value_range is not None:
        lo = max(float(value_range[0]) / t.scale, t.glo)
        hi = min(float(value_range[1]) / t.scale, t.ghi)
        if not lo < hi:
            return np.zeros(0)
        clo, chi = (int(c) for c in t.counts([lo, hi]))
        first, last = clo, chi
        from_bottom = lo <= t.glo + 0.01 * (t.ghi - t.glo)
    elif index_range is not None:
        first, last = max(0, int(index_range[0])), min(n, int(index_range[1]))
        if first >= last:
            return np.zeros(0)
        lo, hi, clo, chi = t.zoom(first, last)
    else:
        lo, hi, clo, chi = t.glo, t.ghi, 0, n
        first, last = 0, n
    if last <= first:
        return np.zeros(0)
    if n == 1:
        return t.d * t.scale
    X, C = t.brackets(lo, hi, clo, chi, from_bottom)
    idx = np.arange(first, last, dtype=np.int64)
    hg = np.searchsorted(C, idx + 1, side="left")  # the first shift with count >= j + 1
    lg = hg - 1  # ... and the last with count <= j
    return np.sort(t.laguerre(idx, X[lg], X[hg], C[lg], C[hg], rtol))


def eigenvalues_by_index(
    d: Any,
    e: Any,
    indices: Any,
    brackets: tuple[Any, Any] | None = None,
    rtol: float = 4 * _EPS,
) -> NDArray[np.float64]:
    """Eigenvalues number ``indices`` (0-based, ascending order of the spectrum) of the
    symmetric tridiagonal ``(d, e)``, in the order given.

    ``brackets`` (lower, upper arrays) must satisfy ``count(lower) <= k < count(upper)``;
    without them the eigenvalues ``min(indices) .. max(indices)`` are all found.
    """
    idx = np.atleast_1d(np.asarray(indices, dtype=np.int64))
    if idx.size == 0:
        return np.zeros(0)
    if brackets is None:
        first = int(idx.min())
        lam = tridiagonal_eigenvalues(d, e, index_range=(first, int(idx.max()) + 1), rtol=rtol)
        return lam[idx - first]
    t = _Scaled(d, e)
    lo = np.asarray(brackets[0], dtype=float) / t.scale
    hi = np.asarray(brackets[1], dtype=float) / t.scale
    unknown = np.full(idx.size, -1, dtype=np.int64)
    return t.laguerre(idx, lo, hi, unknown, unknown, rtol)
