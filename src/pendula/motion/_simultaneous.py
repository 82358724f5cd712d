"""Simultaneous multi-mode shapers (internal): the shortest set of positive impulses on a
uniform time grid that cancels several modes at once.

For a trial duration ``T`` the impulses sit at ``t_i = i T / N``; their amplitudes
``A_i >= 0`` sum to 1 and satisfy, for each mode ``(omega, zeta)`` and each derivative
order ``d`` up to ``derivatives``, the linear conditions
``sum_i A_i t_i^d exp((zeta omega + i omega_d) t_i) = 0`` (real and imaginary parts:
zero residual vibration, and for ``d >= 1`` zero slopes of it with respect to the
frequency). Feasibility is monotone enough in ``T`` for a bisection with
``scipy.optimize.linprog``; the result is never longer than the convolved shaper.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["simultaneous_design"]

Array = NDArray[np.float64]


def _feasible(T: float, omegas: Array, zetas: Array, derivatives: int, grid: int) -> Array | None:
    from scipy.optimize import linprog

    t = np.linspace(0.0, T, grid + 1)
    tau = t / T  # scaled powers keep the rows of the same size
    rows = [np.ones_like(t)]
    rhs = [1.0]
    for w, z in zip(omegas, zetas, strict=True):
        wd = w * np.sqrt(1 - z * z)
        e = np.exp(z * w * (t - T) + 1j * wd * t)
        for d in range(derivatives + 1):
            c = e * tau**d
            rows += [c.real, c.imag]
            rhs += [0.0, 0.0]
    # the last impulse is at T: minimising -A_N keeps it nonzero (the duration is T)
    cost = np.zeros(t.size)
    cost[-1] = -1.0
    res = linprog(
        cost, A_eq=np.array(rows), b_eq=np.array(rhs), bounds=[(0, None)] * t.size, method="highs"
    )
    if res.status != 0:
        return None
    return np.asarray(res.x, dtype=float)


def simultaneous_design(
    omegas: Array, zetas: Array, derivatives: int, upper: float, grid: int = 200, rtol: float = 1e-3
) -> tuple[Array, Array]:
    """Times and amplitudes of the shortest grid shaper (``upper``: a duration known to be
    enough, e.g. the convolved shaper's; the search widens it if needed)."""
    lo, hi = 0.0, float(upper)
    best = _feasible(hi, omegas, zetas, derivatives, grid)
    for _ in range(10):
        if best is not None:
            break
        lo, hi = hi, 1.5 * hi
        best = _feasible(hi, omegas, zetas, derivatives, grid)
    if best is None:  # the convolved shaper's duration suffices on a fine enough grid
        from ..core.errors import ParameterError

        raise ParameterError(
            "grid", f"a finer grid: no positive shaper on {grid} steps cancels these "
            f"{omegas.size} modes within {hi:.3g} s", grid,
        )  # fmt: skip
    while hi - lo > rtol * hi:
        mid = (lo + hi) / 2
        a = _feasible(mid, omegas, zetas, derivatives, grid)
        if a is None:
            lo = mid
        else:
            hi, best = mid, a
    t = np.linspace(0.0, hi, grid + 1)
    keep = best > 1e-12
    a = best[keep]
    return t[keep], a / a.sum()
