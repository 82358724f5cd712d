"""Exact zeros of the undamped transfer functions from the cart to every output.

With ``lambda = w^2``, the string ``Z = K_u - lambda m`` (springs ``k_j = g S_j / l_j``,
beads ``m_j``) and the cart's acceleration ``a`` as input (mass ``i``, 1-based):

``"acceleration"``, ``"position"`` (``X_i``)
    ``X_i / x = k_1 ... k_i det Z_(i+1..n) / det Z``: the zeros are the natural frequencies
    of the sub-chain below mass ``i`` with mass ``i`` held still (``n - i`` of them; none for
    the payload). ``X_i / a`` also has a double pole at ``s = 0``.
``"angle"`` (``phi_i``)
    ``phi_i / a = -N_i X_{i-1} / (l_i den_i)`` with ``N_i`` the apparent mass of everything
    below link ``i`` (bead ``i`` included). Its zeros are the roots of ``N_i``: the free
    vibrations of the beads ``i..n`` with bead ``i`` free (no spring above it), i.e. the
    nonzero frequencies of that free-free sub-string; ``n - i`` of them, one in each interval
    between the frequencies of the sub-chain below mass ``i`` held, and one above them.
``"offset"`` (``u_i``)
    ``u_i / a = e_i^T Z^-1 m 1``: the finite eigenvalues of the bordered pencil
    ``[[Z, m 1], [e_i^T, 0]]`` (size ``n + 1``, ``n - 1`` finite), solved densely in the
    mass-scaled form (``m^-1/2 K_u m^-1/2``). ``u_i = 0`` means that mass ``i`` moves with the
    cart with no force to hold it: the string above it (fixed at the cart and at mass ``i``)
    and the sub-chain below it must pull on it with equal and opposite forces. That force
    balance is not a driving-point function, so these zeros need not interlace with anything
    (they are real for the chains tested).

For the angle, the count of zeros below ``lambda`` follows from the signs of the pivots of
the elimination from the payload up (a Sturm count of the sub-chain) and the sign of
``N_i``, so each zero is found by bisection to full relative accuracy, O(n) per step.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["undamped_zeros"]

_TINY = 1e-300


def _lower(k: NDArray[np.float64], m: NDArray[np.float64], i: int, lam: NDArray[np.float64]):  # type: ignore[no-untyped-def]
    """Count of negative pivots of the sub-chain below bead ``i`` (0-based) and ``N_i``."""
    n = k.size
    N = np.full(lam.shape, m[n - 1])
    cnt = np.zeros(lam.shape, dtype=np.int64)
    for j in range(n - 1, i, -1):  # beads j = n-1 .. i+1 (0-based)
        den = k[j] - lam * N
        den = np.where(den == 0, _TINY, den)
        cnt += den < 0
        N = m[j - 1] + k[j] * (N / den)
    return cnt, N


def _count(chain: Chain, output: str, i: int, lam: NDArray[np.float64]) -> NDArray[np.int64]:
    lin = chain.linear()
    k, m = lin.springs, lin.bead_masses
    c_low, N = _lower(k, m, i, lam)
    if output == "angle":
        return c_low - (N < 0)
    raise AssertionError(output)  # pragma: no cover


def _bisect(chain: Chain, output: str, i: int, nroots: int) -> NDArray[np.float64]:
    lin = chain.linear()
    k, m = lin.springs, lin.bead_masses
    knext = np.concatenate((k[1:], [0.0]))
    top = 4.0 * float(np.max((k + knext) / m))
    want = np.arange(1, nroots + 1)
    lo = np.zeros(nroots)
    hi = np.full(nroots, top)
    for _ in range(400):
        ratio_ok = (lo > 0) & (hi > 4 * lo)
        mid = np.where(lo == 0, hi / 4, np.where(ratio_ok, np.sqrt(lo * hi), 0.5 * (lo + hi)))
        below = _count(chain, output, i, mid) >= want  # the root is below mid
        hi = np.where(below, mid, hi)
        lo = np.where(below, lo, mid)
        if np.all(hi - lo <= 2.5e-16 * hi):
            break
    return 0.5 * (lo + hi)


def undamped_zeros(chain: Chain, output: str, mass: int) -> NDArray[np.complex128]:
    """The zeros' frequencies ``w`` (rad/s, ascending; each the pair ``s = +- i w``; complex
    ``w`` for an offset zero off the imaginary axis) of the
    undamped transfer function from the cart's acceleration to ``output`` of ``mass``
    (1-based).

    Examples
    --------
    >>> from pendula import Chain
    >>> c = Chain.from_ratios(19, mu=1 / 3.46, rho=16.6)
    >>> [undamped_zeros(c, out, 19).size for out in ("acceleration", "angle", "offset")]
    [0, 0, 18]
    >>> [undamped_zeros(c, out, 11).size for out in ("acceleration", "angle", "offset")]
    [8, 8, 18]
    """
    from ..model.chain import Chain as _Chain

    n = chain.n
    i = mass - 1
    if output in ("acceleration", "position"):
        if mass == n:
            return np.zeros(0, dtype=complex)
        sub = _Chain(chain.masses[mass:], chain.lengths[mass:], payload=chain.payload, g=chain.g)
        return np.asarray(sub.modes().omega, dtype=complex)
    if output == "angle":
        if mass == n:
            return np.zeros(0)
        return np.asarray(np.sqrt(_bisect(chain, output, i, n - mass)), dtype=complex)
    return _offset_zeros(chain, i)


def _offset_zeros(chain: Chain, i: int) -> NDArray[np.complex128]:
    from scipy.linalg import eigvals

    from ..core.units import check_memory

    n = chain.n
    check_memory(8.0 * (n + 1) ** 2 * 4, f"the offset zeros of a {n}-link chain")
    if n == 1:
        return np.zeros(0, dtype=complex)
    d, e = chain.linear().symmetric_tridiagonal
    sq = np.sqrt(chain.linear().bead_masses)
    A = np.zeros((n + 1, n + 1))
    A[:n, :n] = np.diag(d) + np.diag(e, 1) + np.diag(e, -1)
    A[:n, n] = sq  # m^1/2 1
    A[n, i] = 1.0 / sq[i]
    B = np.zeros_like(A)
    B[np.arange(n), np.arange(n)] = 1.0
    lam = eigvals(A, B)
    lam = lam[np.isfinite(lam)]
    lam = lam[np.argsort(np.abs(lam))][: n - 1]
    w = np.sqrt(lam.astype(complex))  # s = +- i w
    w = np.where(np.abs(w.imag) <= 1e-12 * np.abs(w), w.real + 0j, w)
    return np.asarray(w[np.argsort(w.real)], dtype=complex)
