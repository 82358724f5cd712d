"""The exact frequency response of a chain with rigid-body links, O(n) per frequency
(internal; the model is :mod:`pendula.model.rigid`).

In the offsets ``u = x 1 - X`` the damped chain is

    Z u = (-w^2 b + i w c) x,   Z X = (Z 1 + w^2 b - i w c) x,
    Z = K_u + i w C_u - w^2 M_u,

``K_u``, ``M_u`` tridiagonal, ``C_u = alpha M_u + beta K_u + diag(c) + C_J`` (Rayleigh
damping in the relative coordinates, as for point masses; drag ``c`` on the bobs' absolute
velocities; joint dampers on the relative angles, ``C_J = T^T C_phi T`` pentadiagonal).
Row sums: ``K_u 1 = k_1 e_1``, ``M_u 1 = b - e_1 e_1`` (the first link's inertial coupling
to the cart), ``C_J 1 = T^T C_phi e_1 / l_1``; so the right-hand side of ``X`` is
``(k_1 + w^2 e_1) e_1 + i w (alpha (b - e_1 e_1) + beta k_1 e_1 + C_J 1)``: the cart drives
the first joint through the first link's spring *and* its inertia. A modal damping ratio is
a modal sum over the shapes of :mod:`pendula.spectrum._rigid`. Each output comes from
its own solve (no ``x - u`` formed), ``phi`` from the better conditioned difference.

Without joint dampers the same system is the beaded string of node masses ``b`` and springs
``kappa_j = k_j (1 + i w beta) + (w^2 - i w alpha) e_j`` hung from the cart, solved by the
point-mass path's continued fraction (every output without subtraction); with joint
dampers (pentadiagonal ``C_u``) by a banded elimination from the payload up.
"""

from __future__ import annotations

from functools import cache
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..core._numba import threads
from ..core.units import check_memory
from ..model.damping import Damping
from .response import Response, joint_bands

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["rigid_parts_u", "rigid_response"]


@cache
def _kernel(name: str = "rigid_banded") -> Any:
    from . import _rigid_jit

    return getattr(_rigid_jit, name)


def rigid_parts_u(chain: Chain, damping: Damping) -> tuple[NDArray[np.float64], ...]:
    """``(kd, kl, md, ml, cd, cl1, cl2, b, c, fk, fc, fm)`` of the rigid chain's ``Z``
    (sub-diagonals ``kl[i] = K[i, i-1]``, ``cl2[i] = C[i, i-2]``) and right-hand sides."""
    p = chain.linear().rigid
    n = chain.n
    k, e, b = p.k, p.e, p.b
    knext = np.concatenate((k[1:], [0.0]))
    kd = k + knext
    kl = np.concatenate(([0.0], -k[1:]))
    md = np.array(p.mass_diagonal)
    ml = np.concatenate(([0.0], e[1:]))
    c = damping.drag_coefficients(n) if damping.has_drag else np.zeros(n)
    a, beta = damping.alpha, damping.beta
    cd = a * md + beta * kd + c
    cl1 = a * ml + beta * kl
    cl2 = np.zeros(n)
    fk = np.zeros(n)
    fk[0] = k[0]
    fm = np.zeros(n)
    fm[0] = e[0]
    fc = a * np.asarray(b, dtype=float)
    fc[0] += -a * e[0] + beta * k[0]
    if damping.has_joints:
        dcd, dcl1, dcl2, dfc = joint_bands(chain, damping)
        cd, cl1, cl2, fc = cd + dcd, cl1 + dcl1, cl2 + dcl2, fc + dfc
    return kd, kl, md, ml, cd, cl1, cl2, np.asarray(b, dtype=float), c, fk, fc, fm


def rigid_response(
    chain: Chain, omegas: NDArray[np.float64], idx: NDArray[np.int64], damping: Damping
) -> Response:
    """``(X, u, phi, resonant)`` per unit cart displacement at masses ``idx`` (0-based,
    ascending), as :func:`pendula.frequency.response.string_response` for point masses."""
    if damping.zeta > 0:
        return _rigid_modal(chain, omegas, idx, damping.zeta)
    lengths = np.ascontiguousarray(chain.lengths, dtype=float)
    idx = np.ascontiguousarray(idx, dtype=np.int64)
    w = np.ascontiguousarray(omegas, dtype=float)
    if not damping.has_joints:
        # the string's continued fraction with kappa_j(w) = k_j (1 + i w beta) + (w^2 - i w
        # alpha) e_j: no subtraction, as accurate as the point-mass path
        p = chain.linear().rigid
        n = chain.n
        c = damping.drag_coefficients(n) if damping.has_drag else np.zeros(n)
        a, beta = float(damping.alpha), float(damping.beta)
        if a or beta or np.any(c):
            kf = 1.0 + 1j * w * beta
            ew = w * w - 1j * w * a
            jw = 1j * w
        else:
            kf, ew, jw = np.ones_like(w), w * w, np.zeros_like(w)
        f = np.ascontiguousarray
        X, u, phi, flag = _kernel("rigid_tridiagonal")(
            f(p.k), f(p.e), f(p.b), f(c, dtype=float), a, kf, ew, jw, w * w, lengths, idx,
            threads(),
        )  # fmt: skip
        return (
            np.asarray(X, dtype=complex), np.asarray(u, dtype=complex),
            np.asarray(phi, dtype=complex), np.asarray(flag),
        )  # fmt: skip
    parts = [np.ascontiguousarray(a, dtype=float) for a in rigid_parts_u(chain, damping)]
    X, u, phi, flag = _kernel()(*parts, w, lengths, idx, threads())
    return X, u, phi, np.asarray(flag)


def _rigid_modal(
    chain: Chain, omegas: NDArray[np.float64], idx: NDArray[np.int64], zeta: float
) -> Response:
    """Modal superposition (O(n^2) for the shapes): ``M_u``-normalised shapes ``v_k``, the
    cart driving mode ``k`` through ``gamma_k = v_k^T b``, so ``u / x'' = sum_k v_k gamma_k /
    (w_k^2 - w^2 + 2 i zeta w_k w)`` and ``X = x - u`` (the modal sum cancels where a mass
    is still: modal damping fills the gap anyway)."""
    n = chain.n
    check_memory(8.0 * n * n * 4, f"modal damping of {n} modes")
    m = chain.modes(shapes=True)
    assert m.offsets is not None and m.angles is not None
    wk = np.asarray(m.omega, dtype=float)
    gamma = m.offsets @ chain.linear().rigid.b
    cu = m.offsets[:, idx] * gamma[:, None]  # (mode, mass): residues of u / x''
    cp = m.angles[:, idx] * gamma[:, None]
    nf = omegas.size
    X = np.empty((nf, idx.size), dtype=complex)
    u = np.empty_like(X)
    phi = np.empty_like(X)
    for start in range(0, nf, 64):
        w = omegas[start : start + 64, None]
        h = -(w**2) / (wk**2 - w**2 + 2j * zeta * wk * w)  # per unit displacement
        u[start : start + 64] = h @ cu
        phi[start : start + 64] = h @ cp
        X[start : start + 64] = 1.0 - u[start : start + 64]
    return X, u, phi, np.zeros(nf, dtype=bool)
