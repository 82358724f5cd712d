"""Exact gradients of a mass's response level (dB) with respect to every mass and length, by
the adjoint of the O(n) banded solve.

In the absolute horizontal positions ``Y = (Y_0 = x, X_1, ..., X_n)`` the chain is a
beaded string whose dynamic stiffness is a sum of rank-one terms, each a quadratic form of
a local difference of ``Y``:

    A(w) = sum_j k~_j a_j a_j^T  - w^2 sum_i m_i e_i e_i^T  + i w sum_i c_i e_i e_i^T
         + i w alpha sum_i m_i (e_i - e_0)(e_i - e_0)^T + i w sum_j cJ_j psi_j psi_j^T,

``a_j^T Y = X_j - X_{j-1}`` (spring ``k_j = g S_j / l_j``, ``k~ = k (1 + i w beta)``), ``m``
the bead masses (payload on the last), ``c`` drag to the ground, ``psi_j^T Y`` the relative
rotation at joint ``j`` (``phi_j - phi_{j-1}``, ``phi_j = (X_{j-1} - X_j) / l_j``). The rows
``1..n`` of ``A Y = 0`` are ``A_r X = -A[1:, 0] x``: pentadiagonal (tridiagonal without
joint dampers), complex symmetric. With ``A_r lam = e_q`` (one extra solve) for the output
mass ``q``, the derivative of ``X_q`` with respect to any parameter ``p`` is

    dX_q/dp = -lam~^T (dA/dp) Y,   lam~ = (0, lam),

i.e. a sum of local products (``-dk~_j (lam_j - lam_{j-1})(Y_j - Y_{j-1})`` per spring,
``w^2 dm_i lam_i X_i`` per bead, ...), and ``dL/dp = 20/ln(10) Re(dX_q/dp / X_q)``. The
springs depend on the masses below them (``dk_j/dm_i = g / l_j`` for ``i >= j``: a
cumulative sum) and on their own length (``-k_j / l_j``); the joint rotations on the
lengths. Everything is O(n) per frequency, vectorised over frequencies (and over a batch
of chains for the optimiser's grid).

Verified against central finite differences (Richardson-extrapolated) of the exact FRF of
:mod:`pendula.frequency` to 1e-6 relative (``tests/test_design_gradients.py``).

Examples
--------
>>> import numpy as np
>>> from pendula import Chain
>>> c = Chain([1.0, 0.5, 1.0], [0.3, 0.2, 0.3], payload=10.0)
>>> g = level_gradient(c, [3.0, 4.0], unit="hz")
>>> g.level.shape, g.masses.shape, g.lengths.shape
((2,), (2, 3), (2, 3))
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.errors import ParameterError
from ..core.units import check_unit, to_rad_s
from ..model.damping import Damping, as_damping

__all__ = ["LevelGradient", "level_gradient", "string_levels", "DB"]

#: dB per neper of amplitude: ``dL = DB * d|X| / |X|``.
DB = 20.0 / np.log(10.0)

Arr = NDArray[Any]


@dataclass(frozen=True)
class LevelGradient:
    """Level ``20 log10 |X_q / x|`` of one mass (dB, shape (frequency,)) and its exact
    derivatives, dB per kg (``masses``) and dB per m (``lengths``), shape (frequency, n)."""

    level: NDArray[np.float64]
    masses: NDArray[np.float64]
    lengths: NDArray[np.float64]


def _solve_penta(d0: Arr, d1: Arr, d2: Arr, rhs: Arr) -> Arr:
    """Solve symmetric pentadiagonal systems without pivoting (top-down elimination).

    ``d0`` (..., n) diagonal, ``d1`` (..., n) with ``d1[..., i] = A[i, i-1]``, ``d2`` (..., n)
    with ``d2[..., i] = A[i, i-2]`` (leading entries unused); ``rhs`` (..., n, r)."""
    n = d0.shape[-1]
    a = d0.astype(complex)
    b = d1.astype(complex)  # A[i, i-1] being eliminated, then the upper entry A[i-1, i]
    x = rhs.astype(complex)
    up1 = np.zeros_like(a)  # U[i, i+1]
    up2 = np.zeros_like(a)  # U[i, i+2]
    up1[..., :-1] = d1[..., 1:]
    if n > 2:
        up2[..., :-2] = d2[..., 2:]
    piv = np.empty_like(a)
    for i in range(n):
        p = a[..., i]
        p = np.where(p == 0, 1e-300, p)
        piv[..., i] = p
        if i + 1 < n:
            f1 = up1[..., i] / p  # multiplier of row i for row i+1 (symmetric)
            a[..., i + 1] -= f1 * up1[..., i]
            if i + 2 < n:
                up1[..., i + 1] -= f1 * up2[..., i]
            x[..., i + 1, :] -= f1[..., None] * x[..., i, :]
        if i + 2 < n:
            f2 = up2[..., i] / p
            a[..., i + 2] -= f2 * up2[..., i]
            x[..., i + 2, :] -= f2[..., None] * x[..., i, :]
    del b
    out = np.empty_like(x)
    for i in range(n - 1, -1, -1):
        s = x[..., i, :]
        if i + 1 < n:
            s = s - up1[..., i, None] * out[..., i + 1, :]
        if i + 2 < n:
            s = s - up2[..., i, None] * out[..., i + 2, :]
        out[..., i, :] = s / piv[..., i, None]
    return out


def _damping_arrays(damping: Damping, n: int) -> tuple[Arr, Arr, float, float]:
    if damping.zeta:
        raise ParameterError(
            "damping", "joints, drag, alpha or beta (modal damping has no local adjoint)"
        )
    cj = damping.joint_coefficients(n) if damping.has_joints else np.zeros(n)
    c = damping.drag_coefficients(n) if damping.has_drag else np.zeros(n)
    return cj, c, float(damping.alpha), float(damping.beta)


def string_levels(
    masses: Arr,
    lengths: Arr,
    payload: float,
    g: float,
    omegas: Arr,
    joints: Arr,
    drag: Arr,
    alpha: float = 0.0,
    beta: float = 0.0,
    mass: int = -1,
    gradient: bool = True,
) -> tuple[Arr, Arr | None, Arr | None]:
    """Levels (dB) of bead ``mass`` (0-based; -1 = payload) and their derivatives.

    ``masses``, ``lengths`` (B, n) for a batch of ``B`` chains; ``joints``, ``drag`` (n,)
    or (B, n); ``omegas`` (F,). Returns ``level`` (B, F) and, with ``gradient``, ``dL/dm``
    and ``dL/dl`` (B, F, n)."""
    m = np.atleast_2d(np.asarray(masses, dtype=float))
    ell = np.atleast_2d(np.asarray(lengths, dtype=float))
    B, n = m.shape
    q = mass % n
    w = np.asarray(omegas, dtype=float)[None, :, None]  # (1, F, 1)
    iw = 1j * w
    mb = m.copy()
    mb[:, -1] += payload
    S = np.cumsum(mb[:, ::-1], axis=1)[:, ::-1]
    k = g * S / ell  # (B, n)
    cj = np.broadcast_to(np.asarray(joints, dtype=float), (B, n))[:, None, :]
    c = np.broadcast_to(np.asarray(drag, dtype=float), (B, n))[:, None, :]
    kt = k[:, None, :] * (1.0 + iw * beta)  # (B, F, n)
    mbf = mb[:, None, :]
    F = w.shape[1]
    # bands of the full (n+1) matrix A, index 0 = the cart
    D0 = np.zeros((B, F, n + 1), dtype=complex)
    D1 = np.zeros((B, F, n + 1), dtype=complex)  # A[i, i-1]
    D2 = np.zeros((B, F, n + 1), dtype=complex)  # A[i, i-2]
    D0[..., 1:] += kt
    D0[..., :-1] += kt
    D1[..., 1:] -= kt
    D0[..., 1:] += -(w**2) * mbf + iw * c + iw * alpha * mbf
    D0[..., 0] += (iw[..., 0] * alpha) * mbf.sum(axis=-1)
    # alpha couples bead i to the cart (row i, column 0): not banded, kept apart
    has_j = bool(np.any(cj))
    inv_l = 1.0 / ell[:, None, :]  # (B, 1, n)
    if has_j:
        # psi_j^T Y over Y_{j-2}, Y_{j-1}, Y_j (j = 1..n): coefficients P0 (on Y_j), P1, P2
        P0 = -inv_l
        P1 = inv_l.copy()
        P1[..., 1:] += inv_l[..., :-1]
        P2 = np.zeros_like(inv_l)
        P2[..., 1:] = -inv_l[..., :-1]
        cw = iw * cj  # (B, F, n)
        jj = np.arange(1, n + 1)
        # psi_j touches columns j (P0), j-1 (P1), j-2 (P2; absent for j = 1)
        D0[..., jj] += cw * P0 * P0
        D0[..., jj - 1] += cw * P1 * P1
        D0[..., jj[1:] - 2] += (cw * P2 * P2)[..., 1:]
        D1[..., jj] += cw * P0 * P1
        D1[..., jj[1:] - 1] += (cw * P1 * P2)[..., 1:]
        D2[..., jj[1:]] += (cw * P0 * P2)[..., 1:]
    # reduced system rows/cols 1..n; forcing -A[1:, 0] x (x = 1)
    col0 = np.zeros((B, F, n), dtype=complex)
    col0[..., 0] = D1[..., 1]
    if n > 1:
        col0[..., 1] = D2[..., 2]
    col0 -= iw * alpha * mbf  # A[i, 0] = -i w alpha m_i
    rhs = np.zeros((B, F, n, 2 if gradient else 1), dtype=complex)
    rhs[..., 0] = -col0
    if gradient:
        rhs[..., q, 1] = 1.0
    sol = _solve_penta(D0[..., 1:], D1[..., 1:], D2[..., 1:], rhs)
    X = sol[..., 0]
    Xq = X[..., q]
    with np.errstate(divide="ignore"):
        level = DB * np.log(np.abs(Xq))
    if not gradient:
        return level, None, None
    lam = sol[..., 1]
    Y = np.concatenate((np.ones((B, F, 1), dtype=complex), X), axis=-1)
    Lt = np.concatenate((np.zeros((B, F, 1), dtype=complex), lam), axis=-1)
    dY = np.diff(Y, axis=-1)  # Y_j - Y_{j-1}, j = 1..n
    dL = np.diff(Lt, axis=-1)
    G_k = -(1.0 + iw * beta) * dL * dY  # dX_q / dk_j
    G_m = (w**2) * lam * X - iw * alpha * lam * (X - 1.0)  # dX_q / dm_bead (direct)
    gkl = G_k * (g * inv_l)  # dX_q/dk_j * dk_j/dm_i, summed over j <= i
    dXdm = G_m + np.cumsum(gkl, axis=-1)
    dXdl = -G_k * (k[:, None, :] * inv_l)
    if has_j:
        # d/dl_k sum_j cJ_j psi_j(lam) psi_j(Y); Phi_k = (v_{k-1} - v_k) / l_k
        phiY = -dY * inv_l
        phiL = -dL * inv_l

        def psi(phi: Arr) -> Arr:
            out = phi.copy()
            out[..., 1:] -= phi[..., :-1]
            return out

        psY, psL = psi(phiY), psi(phiL)
        cw = iw * cj
        term = -cw * (phiL * psY + psL * phiY) * inv_l
        nxt = np.zeros_like(term)
        nxt[..., :-1] = (
            cw[..., 1:] * (psY[..., 1:] * phiL[..., :-1] + psL[..., 1:] * phiY[..., :-1])
        ) * inv_l[..., :-1]
        dXdl = dXdl - (term + nxt)
    with np.errstate(divide="ignore", invalid="ignore"):
        rel_m = (dXdm / Xq[..., None]).real * DB
        rel_l = (dXdl / Xq[..., None]).real * DB
    return level, rel_m, rel_l


def chain_damping_arrays(damping: Any, n: int) -> tuple[Arr, Arr, float, float]:
    """``(joints, drag, alpha, beta)`` of a damping model for a chain of ``n`` links."""
    return _damping_arrays(as_damping(damping), n)


def level_gradient(
    chain: Any,
    frequencies: ArrayLike,
    unit: str = "rad/s",
    damping: Damping | dict[str, Any] | None = None,
    mass: Any = "payload",
    cell: int | None = None,
) -> LevelGradient:
    """The level (dB) of ``mass``'s horizontal acceleration over the cart's, and its exact
    derivatives with respect to every mass (dB/kg) and every length (dB/m).

    Parameters
    ----------
    chain : Chain
    frequencies : array_like
        In ``unit`` (> 0).
    unit : {"rad/s", "hz", "Omega"}
    damping : Damping, dict or None
        Joint dampers, drag, alpha and beta (not modal damping).
    mass : "payload" or int
        Mass number (1 = top).
    cell : int, optional
        For a periodic chain, the derivatives with respect to the ``cell`` masses and
        lengths of its repeating pattern (each shared by every link it repeats on):
        arrays of shape (frequency, cell).
    """
    from ..frequency.frf import parse_masses

    unit = check_unit(unit)
    f = v.frequencies("frequencies", frequencies)
    w = to_rad_s(f, unit, chain.omega0)
    if (w <= 0).any():
        raise ParameterError("frequencies", "> 0", float(f.min()))
    q = int(parse_masses(mass, chain.n)[0]) - 1
    cj, c, alpha, beta = chain_damping_arrays(damping, chain.n)
    lev, gm, gl = string_levels(
        chain.masses[None], chain.lengths[None], chain.payload, chain.g, w, cj, c, alpha, beta, q
    )
    assert gm is not None and gl is not None
    gm, gl = gm[0], gl[0]
    if cell is not None:
        p = v.positive_int("cell", cell)
        P = np.zeros((chain.n, p))
        P[np.arange(chain.n), np.arange(chain.n) % p] = 1.0
        gm, gl = gm @ P, gl @ P
    return LevelGradient(level=lev[0], masses=gm, lengths=gl)
