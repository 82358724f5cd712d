"""Eigenvalues of a symmetric tridiagonal matrix (plain or factored) by Sturm-safeguarded
Laguerre iteration (internal).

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

On a plain tridiagonal the accuracy is that of bisection (absolute ``O(eps ||T||)``). A
positive definite matrix given factored, ``L D L^T`` (a beaded string: ``B B^T`` with ``B``
its bidiagonal factor), is swept by the stationary qd transform instead of forming ``T``.
The entries of ``B`` determine every eigenvalue to high relative accuracy (Demmel & Kahan),
and the qd transform is mixed relatively stable, so its Sturm counts are exact for data a
few ulps away: bisection on them delivers every eigenvalue, however far below the norm, to
full relative accuracy. The factored form therefore has no absolute tolerance anywhere:

* the spectrum's lower end is ``1 / trace(T^-1)`` (positive, within a factor n of
  ``lambda_min``; the trace is a sum of positive terms), not 0;
* a bracket spanning decades is bisected in the logarithm, and the shifts of the first
  multisection are spread in the logarithm as well as in the frequency;
* a Laguerre step is accepted once below ``max(4 eps, 4 sqrt(n) eps)`` relative (the
  rounding level of the derivative sums); if the steps stagnate above it, the lane probes
  beyond its estimate until the count flips and bisects the bracket so found; a step that
  crosses the eigenvalue tightens the bracket and Laguerre goes on from the other side;
* the qd sweeps take the limit ``inf / inf -> 1`` after a pivot of ``-pivmin`` (as
  LAPACK's ``dlaneg``), so that no count is lost to an overflow.

Results are clipped to their Sturm brackets, so eigenvalues and Sturm counts agree.
"""

from __future__ import annotations

from functools import cache, cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core._numba import threads as _threads

__all__ = ["tridiagonal_eigenvalues", "ldl_eigenvalues", "sturm_counts", "eigenvalues_by_index"]

# eigenvalues per sweep: SIMD lanes, a runtime size (a constant is unrolled, not vectorised);
# at least 16, or LLVM leaves the loop scalar and the sweep latency-bound
_LANES = 16
_EPS = float(np.finfo(float).eps)


@cache
def _compiled() -> dict[str, Any]:
    from . import _eigvals_jit as k

    return {"counts": k.counts, "laguerre": k.laguerre, "inverse_trace": k.inverse_trace}


class _Scaled:
    """``(d, e)`` scaled by a power of two to a unit norm (``S2 ~ 1/(x - lambda)^2`` must
    not overflow; Sturm counts alone need no scaling), with ``e^2`` and the pivot floor.

    With ``ldl=True`` the matrix is given factored, ``L D L^T``, as ``d = D`` (the pivots,
    length n) and ``e = D_j l_j^2`` (length n - 1); sweeps then use the stationary qd
    transform, which keeps small eigenvalues to full relative accuracy."""

    def __init__(self, d: Any, e: Any, rescale: bool = True, ldl: bool = False) -> None:
        d = np.asarray(d, dtype=float)
        e = np.asarray(e, dtype=float)
        if d.ndim != 1 or d.size < 1 or e.shape != (d.size - 1,):
            raise ValueError("a tridiagonal matrix needs d of length n >= 1 and e of length n-1")
        if not (np.all(np.isfinite(d)) and np.all(np.isfinite(e))):
            raise ValueError("the tridiagonal matrix must have finite entries")
        if ldl and not (np.all(d > 0) and np.all(e > 0)):
            raise ValueError("a factored L D L^T needs positive pivots D and D l^2")
        self.ldl = ldl
        big = max(float(np.abs(d).max()), float(np.abs(e).max()) if e.size else 0.0)
        self.scale = float(2.0 ** np.round(np.log2(big))) if big > 0 and rescale else 1.0
        self.d = np.ascontiguousarray(d / self.scale) if rescale else np.ascontiguousarray(d)
        if ldl:
            self.dl2 = np.ascontiguousarray(e / self.scale)
            self.e2 = np.ascontiguousarray(self.dl2 * self.d[:-1])
        else:
            self.dl2 = np.zeros(0)
            self.e2 = np.ascontiguousarray((e / self.scale) ** 2)
        self.pivmin = float(np.finfo(float).tiny) * max(1.0, (big / self.scale) ** 2)
        self.n = self.d.size

    @cached_property
    def _gershgorin(self) -> tuple[float, float]:
        if self.ldl:
            # B B^T with B = diag(sqrt D) + subdiag(sqrt dl2): lambda_max = ||B||^2 <=
            # (max sqrt D + max sqrt dl2)^2, no O(n) temporaries
            top = float(np.sqrt(self.d.max())) + (
                float(np.sqrt(self.dl2.max())) if self.dl2.size else 0.0
            )
            hi = top * top * (1 + 8 * _EPS)
            # positive definite: 1 / trace(T^-1) <= lambda_min, within a factor n of it
            # (a positive lower end, so that bisection can work on the logarithm)
            tr = float(_compiled()["inverse_trace"](self.d, self.dl2))
            low = (1.0 - 8 * _EPS * self.n) / tr if np.isfinite(tr) and tr > 0 else 0.0
            return low, hi
        diag = self.d
        ae = np.sqrt(self.e2)
        rad = np.concatenate(([0.0], ae)) + np.concatenate((ae, [0.0]))
        lo, hi = float((diag - rad).min()), float((diag + rad).max())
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
        q = self.dl2 if self.ldl else self.e2
        return np.asarray(_compiled()["counts"](self.d, q, xs, self.pivmin, lanes, self.ldl))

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
        # the factored form: relative accuracy for every eigenvalue, so no absolute floor
        atol = 0.0 if self.ldl else 0.01 * _EPS * max(abs(self.glo), abs(self.ghi))
        args = [np.ascontiguousarray(a) for a in (idx, lo, hi, clo, chi)]
        lam, _ = _compiled()["laguerre"](
            self.d,
            self.e2,
            self.dl2,
            self.ldl,
            *args,
            self.pivmin,
            rtol,
            atol,
            maxit,
            lanes,
            nchunks,
        )
        return np.asarray(lam) * self.scale

    def grid(self, lo: float, hi: float, npts: int, from_bottom: bool) -> NDArray[np.float64]:
        t = np.linspace(0.0, 1.0, npts + 2)[1:-1]
        # from the bottom of a spectrum the frequencies, not their squares, are spread evenly
        xs = lo + (hi - lo) * (t * t if from_bottom else t)
        if self.ldl and lo > 0 and hi > 1e3 * lo:
            # and spectra over many decades need shifts spread evenly in the logarithm too
            decades = np.log10(hi / lo)
            ng = min(npts, int(16 * decades) + 1)
            xg = lo * np.exp(np.log(hi / lo) * np.linspace(0.0, 1.0, ng + 2)[1:-1])
            xs = np.sort(np.concatenate((xs, xg)))
        return xs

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
            a, b = X[bad][rep], X[bad + 1][rep]
            frac = pos / (k[rep] + 1)
            xs = a + (b - a) * frac
            if self.ldl:  # brackets over decades: divide the logarithm
                geo = (a > 0) & (b > 4 * a)
                xs[geo] = a[geo] * np.exp(np.log(b[geo] / a[geo]) * frac[geo])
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


def sturm_counts(d: Any, e: Any, shifts: Any, ldl: bool = False) -> NDArray[np.int64]:
    """Number of eigenvalues of the symmetric tridiagonal ``(d, e)`` (or, with ``ldl``, of
    the factored ``L D L^T`` given as in :func:`ldl_eigenvalues`) below each shift.

    >>> import numpy as np
    >>> sturm_counts(np.full(5, 2.0), np.full(4, -1.0), [0.0, 0.5, 2.5, 5.0]).tolist()
    [0, 1, 3, 5]
    """
    return _Scaled(d, e, rescale=False, ldl=ldl).counts(shifts)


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
    return _solve(_Scaled(d, e), value_range, index_range, rtol)


def ldl_eigenvalues(
    D: Any,
    dl2: Any,
    *,
    value_range: tuple[float, float] | None = None,
    index_range: tuple[int, int] | None = None,
    rtol: float = 4 * _EPS,
) -> NDArray[np.float64]:
    """Eigenvalues (ascending) of the positive definite ``L D L^T``, ``L`` unit lower
    bidiagonal, given as the pivots ``D`` (n, positive) and ``D_j l_j^2`` (n - 1,
    positive): the form of a beaded string, whose small eigenvalues this keeps to full
    relative accuracy (the stationary qd transform, as in LAPACK's MRRR). Arguments as for
    :func:`tridiagonal_eigenvalues`.

    Examples
    --------
    >>> import numpy as np
    >>> D = np.array([2.0, 1.5, 4 / 3])   # -1 2 -1 of order 3: l_j = -1 / D_j
    >>> lam = ldl_eigenvalues(D, 1 / D[:-1])
    >>> bool(np.allclose(lam, [2 - np.sqrt(2), 2, 2 + np.sqrt(2)], rtol=1e-14))
    True
    """
    return _solve(_Scaled(D, dl2, ldl=True), value_range, index_range, rtol)


def _solve(
    t: _Scaled,
    value_range: tuple[float, float] | None,
    index_range: tuple[int, int] | None,
    rtol: float,
) -> NDArray[np.float64]:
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
    ldl: bool = False,
) -> NDArray[np.float64]:
    """Eigenvalues number ``indices`` (0-based, ascending order of the spectrum) of the
    symmetric tridiagonal ``(d, e)``, in the order given.

    ``brackets`` (lower, upper arrays) must satisfy ``count(lower) <= k < count(upper)``;
    without them the eigenvalues ``min(indices) .. max(indices)`` are all found. With
    ``ldl``, ``(d, e)`` is a factored ``L D L^T`` as in :func:`ldl_eigenvalues`.
    """
    idx = np.atleast_1d(np.asarray(indices, dtype=np.int64))
    if idx.size == 0:
        return np.zeros(0)
    t = _Scaled(d, e, ldl=ldl)
    if brackets is None:
        first = int(idx.min())
        lam = _solve(t, None, (first, int(idx.max()) + 1), rtol)
        return lam[idx - first]
    lo = np.asarray(brackets[0], dtype=float) / t.scale
    hi = np.asarray(brackets[1], dtype=float) / t.scale
    unknown = np.full(idx.size, -1, dtype=np.int64)
    return t.laguerre(idx, lo, hi, unknown, unknown, rtol)
