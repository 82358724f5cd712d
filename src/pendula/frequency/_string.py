"""Compiled O(n) kernels of the exact frequency response in the beaded-string form (internal).

The chain is the beaded string of bead masses ``m_i`` and springs ``k_i = g S_i / l_i`` hung
from the cart. With the offsets ``u = x 1 - X`` (``X`` the absolute horizontal positions),

    Z u = (-w^2 m + i w c) x,      Z X = (Z 1 + w^2 m - i w c) x,
    Z = K_u + i w C_u - w^2 diag(m),

the same matrix for both. ``C_u`` holds the spring dampers (Rayleigh ``beta K``), the
dampers to the cart (``alpha M``: ``alpha m_i`` on ``u_i'``), the drag ``c_i`` (to the
ground, on ``X_i'``) and the joint dampers (pentadiagonal).

:func:`string_tridiagonal` eliminates from the payload up without pivoting, which is the
continued fraction of the ratios ``r_i = X_i / X_{i-1}`` (for ``alpha = 0``), carried with
``s_i = 1 - r_i`` by its own recursion:

    E_i = -w^2 m_i + i w (c_i + alpha m_i) + k~_{i+1} s_{i+1},   den_i = k~_i + E_i,
    r_i = k~_i / den_i,   s_i = E_i / den_i,

(``k~ = k (1 + i w beta)``), and, with dampers to the cart, ``sigma_i = 1 - r_i - g_i``
(``F_i = -w^2 m_i + i w c_i + k~_{i+1} sigma_{i+1}``) and ``g_i``, the part of ``X_i``
driven through those dampers. Then from the top, with no subtraction when ``alpha = 0``:

    X_i = r_i X_{i-1} + g_i x,   u_i = sigma_i x + r_i u_{i-1},   l_i phi_i = s_i X_{i-1} - g_i x.

The heavy payload needs no special care: every step scales with the masses below it, so
nothing of size ``rho`` is added to something of size 1 except where the physics does.
A pivot that is exactly zero (a resonance of the sub-chain below, i.e. a zero of the motion
above) is replaced by a relative ``eps`` (a backward error of the size of round-off); at the
top it is a resonance of the chain and the frequency is flagged.

:func:`string_banded` does the same elimination for the pentadiagonal ``Z`` of joint dampers,
with both right-hand sides; each output then comes from its own solve, and ``phi`` from the
better conditioned of ``X_{i-1} - X_i`` and ``u_i - u_{i-1}``.
"""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core._numba import threads

__all__ = ["string_tridiagonal", "string_banded"]


@cache
def _compiled() -> dict[str, Any]:
    # the general (rigid-body) kernels, with the inertia coupling ``e`` absent: the same
    # operations as the point-mass recursion (adding exact zeros), so bit for bit its results
    from . import _rigid_jit

    return {"tridiagonal": _rigid_jit.rigid_tridiagonal, "banded": _rigid_jit.rigid_banded}


Arrays = tuple[
    NDArray[np.complex128], NDArray[np.complex128], NDArray[np.complex128], NDArray[np.bool_]
]


def _f(a: Any) -> NDArray[np.float64]:
    return np.ascontiguousarray(a, dtype=float)


def string_tridiagonal(
    springs: NDArray[np.float64],
    masses: NDArray[np.float64],
    drag: NDArray[np.float64],
    alpha: float,
    beta: float,
    omegas: NDArray[np.float64],
    lengths: NDArray[np.float64],
    idx: NDArray[np.int64],
) -> Arrays:
    """``(X, u, phi)`` per unit cart displacement at beads ``idx`` (0-based, ascending) and
    the flag of frequencies exactly at an undamped resonance; real arithmetic when there is
    no damping."""
    w = _f(omegas)
    damped = bool(alpha or beta or np.any(drag))
    if damped:
        kf = 1.0 + 1j * w * float(beta)
        jw = 1j * w
    else:
        kf = np.ones_like(w)
        jw = np.zeros_like(w)
    k = _f(springs)
    X, u, p, flag = _compiled()["tridiagonal"](
        k, np.zeros_like(k), _f(masses), _f(drag), float(alpha), kf, np.zeros_like(kf), jw,
        w * w, _f(lengths), np.ascontiguousarray(idx, dtype=np.int64), threads(),
    )  # fmt: skip
    return (
        np.asarray(X, dtype=complex),
        np.asarray(u, dtype=complex),
        np.asarray(p, dtype=complex),
        np.asarray(flag),
    )


def string_banded(
    parts: tuple[NDArray[np.float64], ...],
    omegas: NDArray[np.float64],
    lengths: NDArray[np.float64],
    idx: NDArray[np.int64],
) -> Arrays:
    """The same for the pentadiagonal string (joint dampers); ``parts`` from
    :func:`pendula.frequency.damped.string_parts`."""
    kd, kl, cd, cl1, cl2, m, c, fk, fc = (_f(a) for a in parts)
    z = np.zeros_like(m)  # no inertia coupling: md = b = m, ml = fm = 0
    X, u, p, flag = _compiled()["banded"](
        kd, kl, m, z, cd, cl1, cl2, m, c, fk, fc, z, _f(omegas), _f(lengths),
        np.ascontiguousarray(idx, dtype=np.int64), threads(),
    )  # fmt: skip
    return X, u, p, np.asarray(flag)
