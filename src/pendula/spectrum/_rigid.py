"""Natural frequencies and mode shapes of a chain with rigid-body links (internal).

The generalized eigenproblem ``K_u v = lambda M_u v`` of :mod:`pendula.model.rigid` has
both matrices tridiagonal and ``M_u`` positive definite. pendula does not reduce it to a
standard problem (``M_u^-1/2 K_u M_u^-1/2`` is dense): Sturm counts of the pencil (O(n),
:mod:`pendula.spectrum._rigid_jit`) drive a bisection (in the logarithm over decades, from
the same bracket for every eigenvalue, so that any selection gives the same bits) to a
relative ``4 eps``, eigenvalues in parallel; the shapes come
from inverse iteration with one banded LU solve of ``K_u - lambda M_u`` each (O(n) per
mode), ``M_u``-orthogonalised within clusters of close eigenvalues and normalised to
``v^T M_u v = 1``.
"""

from __future__ import annotations

from functools import cache
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["rigid_counts", "rigid_eigenvalues", "rigid_shapes", "upper_bound"]

_EPS = float(np.finfo(float).eps)
#: Below this many pivots a call stays on one thread (starting threads costs more).
_PARALLEL_WORK = 200_000


@cache
def _k() -> Any:
    from . import _rigid_jit

    return _rigid_jit


def _arrays(chain: Chain) -> tuple[NDArray[np.float64], ...]:
    p = chain.linear().rigid
    return tuple(np.ascontiguousarray(a, dtype=float) for a in (p.k, p.e, p.b))


def rigid_counts(chain: Chain, lams: Any) -> NDArray[np.int64]:
    """Number of eigenvalues ``omega^2`` below each of ``lams`` (rad^2/s^2)."""
    x = np.ascontiguousarray(np.atleast_1d(np.asarray(lams, dtype=float)).ravel())
    small = x.size * chain.n < _PARALLEL_WORK
    kernel = _k().pencil_counts_serial if small else _k().pencil_counts
    return np.asarray(kernel(*_arrays(chain), x))


def upper_bound(chain: Chain) -> float:
    """An upper bound of the spectrum: ``lambda_max(K_u) / lambda_min(M_u)`` with
    Gershgorin's bound for ``K_u`` and ``M_u >= diag(m)`` (the links' blocks are positive
    semidefinite), rad^2/s^2."""
    p = chain.linear().rigid
    k = p.k
    kn = np.concatenate((k[1:], [0.0]))
    return float(2.0 * (k + kn).max() / chain.point_masses.min() * (1 + 1e-12))


def rigid_eigenvalues(
    chain: Chain,
    index_range: tuple[int, int] | None = None,
    value_range: tuple[float, float] | None = None,
) -> tuple[NDArray[np.float64], int]:
    """Eigenvalues ``omega^2`` (ascending) and the index of the first: all, those with
    indices ``first <= i < last``, or those in ``[low, high)``."""
    n = chain.n
    top = upper_bound(chain)
    if value_range is not None:
        lo, hi = (float(x) for x in value_range)
        first, last = (int(c) for c in rigid_counts(chain, [lo, min(hi, top)]))
        if hi > top:
            last = n
    elif index_range is not None:
        first, last = max(0, int(index_range[0])), min(n, int(index_range[1]))
    else:
        first, last = 0, n
    if last <= first:
        return np.zeros(0), first
    idx = np.arange(first, last, dtype=np.int64)
    # every eigenvalue bisected from the same bracket [0, top]: modes(), modes(k) and
    # modes(band) give the same bits
    lo_b, hi_b = np.zeros(idx.size), np.full(idx.size, top)
    small = idx.size * chain.n * 64 < _PARALLEL_WORK
    kernel = _k().pencil_bisect_serial if small else _k().pencil_bisect
    lam = kernel(*_arrays(chain), idx, lo_b, hi_b, 4 * _EPS, 400)
    return np.sort(np.asarray(lam)), first


def rigid_shapes(chain: Chain, lam: NDArray[np.float64]) -> NDArray[np.float64]:
    """Offsets ``u`` (rows, mode first) at the eigenvalues ``lam`` (ascending), normalised
    to ``u^T M_u u = 1``."""
    from scipy.linalg import LinAlgError, solve_banded

    p = chain.linear().rigid
    n = chain.n
    Mb = p.mass_banded()  # upper storage
    Kb = p.stiffness_banded()

    def full(ab: NDArray[np.float64]) -> NDArray[np.float64]:
        out = np.zeros((3, n))
        out[0] = ab[0]
        out[1] = ab[1]
        out[2, :-1] = ab[0, 1:]
        return out

    M3, K3 = full(Mb), full(Kb)

    def matvec(v: NDArray[np.float64]) -> NDArray[np.float64]:
        y = M3[1] * v
        y[:-1] += M3[0, 1:] * v[1:]
        y[1:] += M3[2, :-1] * v[:-1]
        return y

    out = np.zeros((lam.size, n))
    rng = np.random.default_rng(12345)
    start = 0
    for j, x in enumerate(lam):
        if j > 0 and x - lam[j - 1] > 1e-7 * abs(x):
            start = j  # a new cluster of close eigenvalues
        v = rng.standard_normal(n)
        shift = x * (1 - 64 * _EPS) if x > 0 else -1e-300
        A = K3 - shift * M3
        for _ in range(3):
            try:
                v = solve_banded((1, 1), A, matvec(v), check_finite=False)
            except LinAlgError:  # exactly singular: move the shift by a few ulps
                shift *= 1 - 1e3 * _EPS
                A = K3 - shift * M3
                v = solve_banded((1, 1), A, matvec(v), check_finite=False)
            for i in range(start, j):  # M-orthogonal to the cluster's earlier vectors
                v -= (out[i] @ matvec(v)) * out[i]
            v /= np.sqrt(v @ matvec(v))
        out[j] = v
    return out
