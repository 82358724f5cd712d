"""Compiled kernels of the global design search (internal); numba is imported on first use.

A candidate is a point ``u`` of the unit cube (the genotype): ``2 p + 1`` coordinates, the
first ``p`` the free masses (log-spaced between the bounds, or an index into the
catalogue), the next ``p`` the free lengths (log-spaced), ``p = n`` for a graded chain and
the cell's links for a periodic one (link ``i`` takes the free value ``i % p``), and the
last the fill ``f``: the chain's length is ``min(1, 0.5 + 0.6 f)`` of the hook height (a
shorter chain can push its upper modes above a wide band; the full height, best for most
specs, is the top sixth of the fill's range).
Decoding repairs it into the spec's constraints, elementwise so that a periodic chain
stays periodic:

- the lengths are scaled, each clipped to its bounds, until they add up to that fill of
  the hook height (the total length that the bounds allow, if less): bisection on the
  scale;
- the masses, if over the budget ``total_mass - payload``, are scaled down the same way
  (from a catalogue: the heaviest free value steps down the catalogue until under it);
- from a length catalogue, the lengths are its entries (an index, as for the masses) and the
  longest free value steps down the catalogue until the chain is within that fill.

The level is that of the *undamped* chain (PHYSICS.md, "Designing for a band"): the output
``X_q / x`` of the payload has only poles, and ``log |X_n/x|`` is convex in ``w^2`` between
consecutive poles, so over a band free of modes the worst level is at one of the band's two
edges: two O(n) evaluations, exact. A mass above the payload (``q < n - 1``) has zeros too:
there the level is taken on the frequencies given. A chain with a mode inside the band
widened by the margin (Sturm counts at its edges, the negative pivots of the bottom-up
factorisation of ``K_u - w^2 M``) scores ``INFEASIBLE + 10 * (modes inside)``.
"""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core._numba import load_numba

__all__ = ["INFEASIBLE", "screen", "decode"]

#: Score (dB) of a chain with a mode inside the guarded band (plus 10 per mode).
INFEASIBLE = 1000.0
_LN10 = 2.302585092994046
_EPS = 2.220446049250313e-16


@cache
def _compiled() -> dict[str, Any]:
    nb = load_numba()

    @nb.njit(cache=True)
    def scale_into(x, cnt, lo, hi, target, out):  # pragma: no cover - compiled
        # out_i = clip(s x_i, lo, hi) with sum cnt_i out_i = target (bisection on log s)
        p = x.size
        top = 0.0
        bot = 0.0
        for i in range(p):
            top += cnt[i] * hi
            bot += cnt[i] * lo
        if target >= top:
            for i in range(p):
                out[i] = hi
            return
        if target <= bot:
            for i in range(p):
                out[i] = lo
            return
        a = lo / np.max(x)  # every value at its lower bound: total <= target
        b = hi / np.min(x)  # every value at its upper bound: total >= target
        for _ in range(40):
            mid = 0.5 * (a + b)
            tot = 0.0
            for i in range(p):
                tot += cnt[i] * min(max(mid * x[i], lo), hi)
            if tot > target:
                b = mid
            else:
                a = mid
        # the exact scale of the free values with the clipped ones of the bracket held
        fixed = 0.0
        free = 0.0
        for i in range(p):
            v = a * x[i]
            if v <= lo:
                fixed += cnt[i] * lo
            elif v >= hi:
                fixed += cnt[i] * hi
            else:
                free += cnt[i] * x[i]
        s = a
        if free > 0:
            s = max(a, min(b, (target - fixed) / free))
        tot = 0.0
        for i in range(p):
            out[i] = min(max(s * x[i], lo), hi)
            tot += cnt[i] * out[i]
        if tot > target:  # rounding: never over the budget
            for i in range(p):
                out[i] = min(max(a * x[i], lo), hi)

    @nb.njit(cache=True)
    def from_catalogue(u, cnt, cat, budget, out):  # pragma: no cover - compiled
        # out_i = cat[floor(u_i K)]; the largest steps down the catalogue while over budget
        p = u.size
        K = cat.size
        idx = np.empty(p, dtype=np.int64)
        tot = 0.0
        for i in range(p):
            j = int(u[i] * K)
            idx[i] = min(max(j, 0), K - 1)
            tot += cnt[i] * cat[idx[i]]
        for _ in range(K * p):
            if tot <= budget * (1 + 1e-12):
                break
            best = -1
            for i in range(p):
                if idx[i] > 0 and (best < 0 or cat[idx[i]] > cat[idx[best]]):
                    best = i
            if best < 0:
                break
            tot -= cnt[best] * (cat[idx[best]] - cat[idx[best] - 1])
            idx[best] -= 1
        for i in range(p):
            out[i] = cat[idx[i]]

    @nb.njit(cache=True)
    def decode_one(
        u, p, cnt, mlo, mhi, llo, lhi, budget, total_l, cat, lcat, m, ell
    ):  # pragma: no cover - compiled
        xm = np.empty(p)
        xl = np.empty(p)
        fill = min(1.0, 0.5 + 0.6 * u[2 * p])
        if lcat.size:
            from_catalogue(u[p : 2 * p], cnt, lcat, total_l * fill, ell)
        else:
            for i in range(p):
                xl[i] = llo * np.exp(u[p + i] * np.log(lhi / llo))
            scale_into(xl, cnt, llo, lhi, total_l * fill, ell)
        if cat.size:
            from_catalogue(u[:p], cnt, cat, budget, m)
        else:
            tot = 0.0
            for i in range(p):
                xm[i] = mlo * np.exp(u[i] * np.log(mhi / mlo))
                tot += cnt[i] * xm[i]
            if tot > budget:
                scale_into(xm, cnt, mlo, mhi, budget, m)
            else:
                for i in range(p):
                    m[i] = xm[i]

    @nb.njit(cache=True)
    def sturm(k, mb, lam):  # pragma: no cover - compiled
        n = k.size
        ks = 0.0
        snx = 0.0
        neg = 0
        for i in range(n - 1, -1, -1):
            E = -lam * mb[i] + ks * snx
            den = k[i] + E
            if den == 0:
                den = (abs(k[i]) + abs(E)) * _EPS
            if den < 0:
                neg += 1
            snx = E / den
            ks = k[i]
        return neg

    @nb.njit(cache=True)
    def level(k, mb, w2, q):  # pragma: no cover - compiled
        # 20 log10 |X_q / x| of the undamped string at w^2 (q 0-based)
        n = k.size
        ks = 0.0
        snx = 0.0
        logs = 0.0
        for i in range(n - 1, -1, -1):
            E = -w2 * mb[i] + ks * snx
            den = k[i] + E
            if den == 0:
                den = (abs(k[i]) + abs(E)) * _EPS
            if i <= q:
                logs += np.log(abs(k[i] / den))
            snx = E / den
            ks = k[i]
        return 20.0 * logs / _LN10

    @nb.njit(cache=True)
    def screen(
        U,
        n,
        p,
        cnt,
        mlo,
        mhi,
        llo,
        lhi,
        budget,
        total_l,
        cat,
        lcat,
        payload,
        g,
        q,
        w,
        glo2,
        ghi2,
    ):  # pragma: no cover - compiled
        B = U.shape[0]
        out = np.empty(B)
        for b in range(B):
            mf = np.empty(p)
            lf = np.empty(p)
            decode_one(U[b], p, cnt, mlo, mhi, llo, lhi, budget, total_l, cat, lcat, mf, lf)
            mb = np.empty(n)
            k = np.empty(n)
            for i in range(n):
                mb[i] = mf[i % p]
            mb[n - 1] += payload
            S = 0.0
            for i in range(n - 1, -1, -1):
                S += mb[i]
                k[i] = g * S / lf[i % p]
            inside = sturm(k, mb, ghi2) - sturm(k, mb, glo2)
            if inside > 0:
                out[b] = 1000.0 + 10.0 * inside
                continue
            worst = -np.inf
            for f in range(w.size):
                lev = level(k, mb, w[f] * w[f], q)
                if lev > worst:
                    worst = lev
            out[b] = worst
        return out

    @nb.njit(cache=True)
    def decode(U, n, p, cnt, mlo, mhi, llo, lhi, budget, total_l, cat, lcat):  # pragma: no cover
        B = U.shape[0]
        M = np.empty((B, n))
        L = np.empty((B, n))
        mf = np.empty(p)
        lf = np.empty(p)
        for b in range(B):
            decode_one(U[b], p, cnt, mlo, mhi, llo, lhi, budget, total_l, cat, lcat, mf, lf)
            for i in range(n):
                M[b, i] = mf[i % p]
                L[b, i] = lf[i % p]
        return M, L

    return {"screen": screen, "decode": decode}


def _args(geno: dict[str, Any]) -> tuple[Any, ...]:
    return (
        int(geno["n"]), int(geno["p"]), np.ascontiguousarray(geno["cnt"], dtype=float),
        float(geno["mlo"]), float(geno["mhi"]), float(geno["llo"]), float(geno["lhi"]),
        float(geno["budget"]), float(geno["total_length"]),
        np.ascontiguousarray(geno["catalogue"], dtype=float),
        np.ascontiguousarray(geno["length_catalogue"], dtype=float),
    )  # fmt: skip


def screen(
    U: NDArray[np.float64], geno: dict[str, Any], payload: float, g: float, q: int,
    omegas: NDArray[np.float64], guard: tuple[float, float],
) -> NDArray[np.float64]:  # fmt: skip
    """Scores (dB) of the genotypes ``U`` (B, 2p + 1): the undamped worst level at ``omegas``
    (rad/s; the band's edges for the payload), or :data:`INFEASIBLE` plus 10 per mode
    inside ``guard`` (rad/s)."""
    f = _compiled()["screen"]
    return np.asarray(
        f(np.ascontiguousarray(U, dtype=float), *_args(geno), float(payload), float(g), int(q),
          np.ascontiguousarray(omegas, dtype=float), guard[0] ** 2, guard[1] ** 2)
    )  # fmt: skip


def decode(
    U: NDArray[np.float64], geno: dict[str, Any]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The masses and lengths (B, n) of the genotypes ``U`` (B, 2p + 1)."""
    M, L = _compiled()["decode"](np.ascontiguousarray(U, dtype=float), *_args(geno))
    return np.asarray(M), np.asarray(L)
