"""Minimum-time point-to-point moves with zero residual sway of chosen modes.

The cart's acceleration is piecewise constant on ``steps`` equal intervals of the move time
``T``: ``a_j``. Everything asked of the move is linear in ``a``:

* it ends at rest: ``sum_j a_j h = 0``, at the distance: ``sum_j a_j h^2 (N - j - 1/2) = D``;
* ``|a_j| <= a_max`` and ``|v_i| <= v_max`` at every node (the velocity is piecewise
  linear, so its extremes are at nodes);
* no residual sway of mode k: the Laplace transform of the acceleration vanishes at the
  mode's pole ``p_k = -zeta omega + i omega_d`` (its real and imaginary parts):
  ``sum_j a_j integral_{jh}^{(j+1)h} exp(-p_k t) dt = 0``.

Feasibility of that linear program (``scipy.optimize.linprog``, HiGHS) is monotone in ``T``
(a feasible move can be slowed down), so the minimum time is found by bisection.

>>> from pendula import Chain
>>> c = Chain.uniform(1, mass=100.0, length=4.0)
>>> mv = minimum_time_move(c, 2.0, 0.5, 0.5, steps=60)
>>> round(mv.distance, 9), bool(mv.duration < 4 + 2 * 3.14159 / c.modes().omega[0])
(2.0, True)
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..core import validate as v
from ..core.errors import ParameterError
from ..time.excitations import PointToPoint
from .chain_shapers import mode_poles, select_modes
from .shaped import PiecewiseAcceleration

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain
    from ..model.damping import Damping

__all__ = ["minimum_time_move", "feasible_move", "check_steps", "MAX_STEPS"]

Array = NDArray[np.float64]
#: Most acceleration steps of a minimum-time move. Each linear program holds dense
#: (4 steps) x (2 steps) constraints (about 72 steps^2 bytes, 290 MB at 2000) and its solve
#: grows about as steps^2.7 (measured: 2 s at 200 steps, 21 s at 1000, 140 s at 2000, for
#: the whole bisection), so 2000 steps is minutes and 10^4 would be hours.
MAX_STEPS = 2000


def check_steps(steps: Any) -> int:
    """``steps`` as an int from 4 to :data:`MAX_STEPS`, or a ParameterError."""
    ns = v.positive_int("steps", steps, minimum=4)
    if ns > MAX_STEPS:
        raise ParameterError(
            "steps", f"an integer from 4 to {MAX_STEPS} (the move's linear programs are dense, "
            "about 72 x steps^2 bytes, and their solve time grows as steps^2.7)", ns,
        )  # fmt: skip
    return ns


def feasible_move(
    T: float,
    distance: float,
    v_max: float,
    a_max: float,
    poles: NDArray[np.complex128],
    steps: int,
    smooth: bool = False,
) -> Array | None:
    """The accelerations of a move of duration ``T`` meeting every constraint, or None.
    With ``smooth`` the one of least total variation ``sum |a_(j+1) - a_j|`` (fewest and
    smallest jumps), else any vertex of the feasible set."""
    from scipy.optimize import linprog

    n = steps
    h = T / n
    j = np.arange(n)
    rows = [np.full(n, h), h * h * (n - j - 0.5)]
    rhs = [0.0, distance]
    edges = np.arange(n + 1) * h
    for p in poles:
        e = np.exp(-p * edges)
        c = (e[:-1] - e[1:]) / p
        c = c / np.abs(c).max()
        rows += [c.real, c.imag]
        rhs += [0.0, 0.0]
    a_eq = np.array(rows)
    lower = np.tril(np.full((n, n), h))[:-1]  # velocities at nodes 1..N-1
    a_ub = np.vstack((lower, -lower))
    b_ub = np.full(2 * (n - 1), v_max)
    bounds: list[tuple[float, float | None]] = [(-a_max, a_max)] * n
    cost = np.zeros(n)
    if smooth:  # extra variables d_j >= |a_(j+1) - a_j|, j = -1..n-1 (a_-1 = a_n = 0)
        diff = np.eye(n + 1, n, 0) - np.eye(n + 1, n, -1)
        a_ub = np.block(
            [
                [a_ub, np.zeros((a_ub.shape[0], n + 1))],
                [diff, -np.eye(n + 1)],
                [-diff, -np.eye(n + 1)],
            ]
        )
        b_ub = np.concatenate((b_ub, np.zeros(2 * (n + 1))))
        a_eq = np.hstack((a_eq, np.zeros((a_eq.shape[0], n + 1))))
        bounds += [(0.0, None)] * (n + 1)
        cost = np.concatenate((cost, np.ones(n + 1)))
    res = linprog(
        cost, A_ub=a_ub, b_ub=b_ub, A_eq=a_eq, b_eq=np.array(rhs), bounds=bounds, method="highs"
    )
    return np.asarray(res.x[:n], dtype=float) if res.status == 0 else None


def minimum_time_move(
    chain: Chain,
    distance: float,
    v_max: float,
    a_max: float,
    modes: Any = None,
    damping: Damping | None = None,
    threshold: float = 0.01,
    steps: int = 200,
    rtol: float = 1e-3,
    smooth: bool = True,
) -> PiecewiseAcceleration:
    """The shortest move over ``distance`` (m) within ``v_max`` (m/s) and ``a_max``
    (m/s^2) that leaves no residual sway in ``modes`` (indices, 0 = lowest; default those
    with more than ``threshold`` of the payload's residual sway after the unshaped
    trapezoidal move), damped poles with ``damping``. ``steps``
    acceleration intervals; the time is bisected to ``rtol``; with ``smooth`` the move
    found at that time is the one of least total variation of the acceleration."""
    d = v.positive_scalar("distance", distance)
    vm = v.positive_scalar("v_max", v_max)
    am = v.positive_scalar("a_max", a_max)
    ns = check_steps(steps)
    tol = v.positive_scalar("rtol", rtol)
    idx = select_modes(chain, modes, threshold, PointToPoint(d, vm, am))
    wn, zeta = mode_poles(chain, idx, damping)
    poles = -zeta * wn + 1j * wn * np.sqrt(1 - zeta**2)
    lo = PointToPoint(d, vm, am).duration  # no move within the limits is faster
    hi = lo + 2 * np.pi / float(wn.min())
    best = feasible_move(hi, d, vm, am, poles, ns)
    for _ in range(20):
        if best is not None:
            break
        lo, hi = hi, 2 * hi
        best = feasible_move(hi, d, vm, am, poles, ns)
    if best is None:
        periods = PointToPoint(d, vm, am).duration * float(wn.max()) / (2 * np.pi)
        err = ParameterError(
            "steps",
            f"enough acceleration steps to shape the move (it lasts {periods:.3g} periods of "
            "the fastest mode cancelled; give a few steps per period, or a shorter move)",
            ns,
        )
        err.core = (
            f"the minimum-time move found none within {ns} acceleration steps (the move lasts "
            f"{periods:.3g} periods of the fastest mode cancelled)"
        )
        raise err
    while hi - lo > tol * hi:
        mid = (lo + hi) / 2
        a = feasible_move(mid, d, vm, am, poles, ns)
        if a is None:
            lo = mid
        else:
            hi, best = mid, a
    if smooth:
        best = feasible_move(hi, d, vm, am, poles, ns, smooth=True)
        assert best is not None  # hi was feasible
    return PiecewiseAcceleration(best, hi)
