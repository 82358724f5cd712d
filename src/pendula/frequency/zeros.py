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

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["undamped_zeros", "damped_zeros"]

_TINY = 1e-300


def _lower(
    k: NDArray[np.float64], m: NDArray[np.float64], i: int, lam: NDArray[np.float64]
) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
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
    from ..model.rigid import require_point_masses

    require_point_masses(chain, "the transfer function's zeros")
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
            return np.zeros(0, dtype=complex)
        return np.asarray(np.sqrt(_bisect(chain, output, i, n - mass)), dtype=complex)
    return _offset_zeros(chain, i)


def _offset_per_acceleration(
    chain: Chain, i: int, lam: NDArray[np.complex128]
) -> NDArray[np.complex128]:
    """``u_i / a`` at complex ``lambda = w^2`` by the subtraction-free recursion of the
    frequency response (``Q_i = Q_{i-1} + P_{i-1} t_i``), vectorised over ``lambda``."""
    lin = chain.linear()
    k, m = lin.springs, lin.bead_masses
    n = k.size
    t = np.empty((n, lam.size), dtype=complex)
    r = np.empty_like(t)
    N = np.full(lam.shape, m[n - 1], dtype=complex)
    for j in range(n - 1, -1, -1):
        den = k[j] - lam * N
        den = np.where(den == 0, _TINY, den)
        t[j] = N / den
        r[j] = k[j] / den
        if j:
            N = m[j - 1] + k[j] * t[j]
    P = np.ones(lam.shape, dtype=complex)
    Q = np.zeros(lam.shape, dtype=complex)
    for j in range(i + 1):
        Q = Q + P * t[j]
        P = P * r[j]
    return Q


def _polish_offset(chain: Chain, i: int, lam: NDArray[np.complex128]) -> NDArray[np.complex128]:
    """Secant steps on the exact ``u_i / a`` from the pencil's approximations (whose
    accuracy the mass-scaled pencil limits for a heavy payload); a step that does not
    converge keeps the pencil's value."""
    x0 = lam.copy()
    x1 = lam * (1 + 1e-7) + 1e-300
    f0 = _offset_per_acceleration(chain, i, x0)
    f1 = _offset_per_acceleration(chain, i, x1)
    done = np.zeros(lam.shape, dtype=bool)
    for _ in range(40):
        with np.errstate(divide="ignore", invalid="ignore"):
            step = f1 * (x1 - x0) / (f1 - f0)
        ok = np.isfinite(step) & ~done
        x2 = np.where(ok, x1 - step, x1)
        done |= ~ok | (np.abs(x2 - x1) <= 4e-16 * np.abs(x2))
        x0, f0 = x1, f1
        x1 = x2
        if done.all():
            break
        f1 = _offset_per_acceleration(chain, i, x1)
    good = np.abs(x1 - lam) <= 1e-3 * np.abs(lam)
    return np.where(good, x1, lam)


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
    lam = lam[np.argsort(np.abs(lam))][: n - 1].astype(complex)
    lam = _polish_offset(chain, i, lam)
    w = np.sqrt(lam)  # s = +- i w
    w = np.where(np.abs(w.imag) <= 1e-12 * np.abs(w), w.real + 0j, w)
    return np.asarray(w[np.argsort(w.real)], dtype=complex)


def _quadratic_eigenvalues(
    K: NDArray[np.float64], C: NDArray[np.float64], m: NDArray[np.float64]
) -> NDArray[np.complex128]:
    """Eigenvalues ``s`` of ``(K + s C + s^2 diag(m)) v = 0`` (dense, mass-scaled)."""
    from scipy.linalg import eigvals

    sq = np.sqrt(m)
    k = K / np.outer(sq, sq)
    c = C / np.outer(sq, sq)
    p = m.size
    A = np.block([[np.zeros((p, p)), np.eye(p)], [-k, -c]])
    return np.asarray(eigvals(A), dtype=complex)


def _string_dense(
    chain: Chain, damping: Any, first: int, free_top: bool
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Dense ``(K, C, m)`` of the beads ``first..n-1`` (0-based): held at bead ``first - 1``
    (the spring ``k_first`` to a fixed point) or, with ``free_top``, with no spring above."""
    lin = chain.linear()
    k, m = lin.springs, lin.bead_masses
    n = chain.n
    c = damping.drag_coefficients(n) if damping.has_drag else np.zeros(n)
    p = n - first
    # springs between consecutive beads, plus the top spring when held
    K = np.zeros((p, p))
    if not free_top:
        K[0, 0] += k[first]
    for j in range(first + 1, n):
        a = j - first
        K[a - 1 : a + 1, a - 1 : a + 1] += k[j] * np.array([[1.0, -1.0], [-1.0, 1.0]])
    C = damping.beta * K + np.diag(c[first:])
    return K, C, m[first:]


def damped_zeros(chain: Chain, damping: Any, output: str, mass: int) -> NDArray[np.complex128]:
    """Zeros of the damped transfer function (see :func:`_pencil_zeros`). Without joint
    dampers or ``alpha`` the theorems of the undamped chain still hold with the damped
    sub-systems: the zeros of ``X_i`` are the poles of the damped sub-chain below mass ``i``
    held, those of ``phi_i`` the poles of the damped free-top sub-string (less its
    rigid-body ``s = 0``); both come from small quadratic eigenproblems."""
    from ..model.rigid import require_point_masses

    require_point_masses(chain, "the transfer function's zeros")
    n = chain.n
    i = mass - 1
    if output == "offset":
        return _pencil_zeros(chain, damping, output, mass, check=False)
    if damping.has_joints or damping.alpha:
        return _pencil_zeros(chain, damping, output, mass)
    if output in ("position", "acceleration"):
        if mass == n:
            return np.zeros(0, dtype=complex)
        return _quadratic_eigenvalues(*_string_dense(chain, damping, mass, free_top=False))
    z = _quadratic_eigenvalues(*_string_dense(chain, damping, i, free_top=True))
    drop = 2 if not np.any(damping.drag_coefficients(n)[i:] if damping.has_drag else 0) else 1
    return np.asarray(z[np.argsort(np.abs(z))][drop:], dtype=complex)


def _pencil_zeros(
    chain: Chain, damping: Any, output: str, mass: int, check: bool = True
) -> NDArray[np.complex128]:
    """Zeros (complex ``s``, rad/s) of the damped transfer function from the cart's
    acceleration to ``output`` of ``mass``: the finite eigenvalues of the bordered quadratic
    pencil ``[[K_u + s C_u + s^2 m, b(s)], [c^T, 0]]`` of the beaded string (the absolute
    positions for ``"position"``/``"acceleration"``, the offsets otherwise), linearised to
    ``2 (n + 1)`` and scaled by ``m^-1/2``. Dense: O(n^3)."""
    from scipy.linalg import eigvals

    from ..core.units import check_memory
    from .response import string_parts

    n = chain.n
    check_memory(8.0 * (2 * n + 2) ** 2 * 4, f"the damped zeros of a {n}-link chain")
    kd, kl, cd, cl1, cl2, m, c, fk, fc = string_parts(chain, damping)

    def sym(
        d0: NDArray[np.float64], d1: NDArray[np.float64], d2: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        A = np.diag(d0) + np.diag(d1[1:], -1) + np.diag(d1[1:], 1)
        if n > 2:
            A += np.diag(d2[2:], -2) + np.diag(d2[2:], 2)
        return A

    sq = np.sqrt(m)
    K = sym(kd, kl, np.zeros(n)) / np.outer(sq, sq)
    C = sym(cd, cl1, cl2) / np.outer(sq, sq)
    row = np.zeros(n)
    i = mass - 1
    if output in ("position", "acceleration"):
        b0, b1 = fk / sq, fc / sq
        row[i] = 1.0 / sq[i]
    else:
        b0, b1 = (c / sq, sq) if np.any(c) else (sq, np.zeros(n))
        row[i] = 1.0 / sq[i]
        if output == "angle" and i > 0:
            row[i - 1] = -1.0 / sq[i - 1]
    N = n + 1
    P0 = np.zeros((N, N))
    P1 = np.zeros((N, N))
    P0[:n, :n], P0[:n, n], P0[n, :n] = K, b0, row
    P1[:n, :n], P1[:n, n] = C, b1
    P2 = np.zeros((N, N))
    P2[:n, :n] = np.eye(n)
    A = np.block([[np.zeros((N, N)), np.eye(N)], [-P0, -P1]])
    B = np.block([[np.eye(N), np.zeros((N, N))], [np.zeros((N, N)), P2]])
    z = eigvals(A, B)
    scale = float(np.sqrt(np.max(np.abs(np.diag(K))))) + float(np.max(np.abs(np.diag(C))))
    z = z[np.isfinite(z) & (np.abs(z) < 1e6 * scale)]
    if not check:
        return np.asarray(z, dtype=complex)
    # The leading coefficients of the numerator cancel exactly (e.g. phi_i = (u_i -
    # u_{i-1}) / l_i, or the forcing of the joint dampers at two beads) but not in floating
    # point, which leaves spurious finite eigenvalues; keep a candidate only where the
    # transfer function itself (one banded solve) is small beside its neighbourhood.

    def h(s: complex) -> float:
        Z = K + s * C + s * s * np.eye(n)
        return float(abs(row @ np.linalg.solve(Z, b0 + s * b1)))

    def ring(s: complex, r: float) -> float:
        return max(h(s + r), h(s - r), h(s + 1j * r), h(s - 1j * r))

    keep = []
    for s in z:
        r = max(abs(s), 1e-300)
        near, far = ring(s, 1e-6 * r), ring(s, 1e-2 * r)
        # a zero: |H| grows linearly away from it (near / far ~ 1e-4), far above round-off
        if near > 0 and h(s) < 1e-3 * near and near < 1e-2 * far:
            keep.append(s)
    return np.asarray(keep, dtype=complex)
