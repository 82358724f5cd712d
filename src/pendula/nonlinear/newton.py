"""Newton's method on the harmonic-balance equations, plain and bordered (internal).

Each step assembles the block-banded Jacobian, factorises it (O(n H^3)) and solves; extra
unknowns (the continuation parameter, an unfolding parameter) border it and cost a few more
banded solves (:func:`pendula.nonlinear._banded.bordered_solve`). Convergence: the scaled
step below ``tol`` times the scaled solution's size; the test is on the step, which Newton's
quadratic convergence makes one step smaller than the remaining error.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..core.errors import PendulaError
from ._banded import BandedLU, bordered_solve
from .system import HBSystem

__all__ = [
    "NoConvergence",
    "newton_fixed",
    "newton_bordered",
    "converged",
    "relative_step",
    "TOL",
    "MAX_ITER",
    "NOISE",
]

Array = NDArray[np.float64]

#: Relative size of the last Newton step at convergence.
TOL = 1e-12
#: Newton steps before giving up (a continuation then shortens its step).
MAX_ITER = 25


class NoConvergence(PendulaError):
    """Newton did not converge (continuation shortens its step; what reaches the user is
    one line naming the amplitude, like a refused input)."""


@dataclass
class Solved:
    """A converged solution and the number of Newton steps it took."""

    z: Array
    iterations: int
    lu: BandedLU | None = None  # the last Jacobian's factors (one step before z)
    dmu: Array | None = None  # dR/dmu there (bordered solves)


#: Below this relative step, a step that does not halve is rounding noise: converged.
NOISE = 1e-9


def relative_step(dz: Array, z: Array) -> float:
    """``max |dz| / max |z|``."""
    scale = float(np.max(np.abs(z))) if z.size else 0.0
    return float(np.max(np.abs(dz))) / max(scale, 1e-300)


def diverging(step: float, previous: float, iteration: int) -> bool:
    """From the third step on, a step above :data:`NOISE` that grew: Newton has left its
    basin (the continuation then shortens its step instead of iterating on)."""
    return iteration >= 3 and step > NOISE and step > previous


def converged(step: float, previous: float, tol: float) -> bool:
    """The step is below ``tol``, or below :data:`NOISE` without having halved (Newton
    converges quadratically; a step that stops shrinking there is the rounding floor of
    the residual, ~1e-13 relative for the chains the tests use)."""
    return step <= tol or (step <= NOISE and step > 0.5 * previous)


def newton_fixed(
    system: HBSystem, z: Array, omega: float, amplitude: float,
    tol: float = TOL, max_iter: int = MAX_ITER,
) -> Solved:  # fmt: skip
    """Solve ``R(z; omega, A) = 0`` from ``z``."""
    z = z.copy()
    prev = np.inf
    for it in range(1, max_iter + 1):
        R = system.residual(z, omega, amplitude)
        lu, _, _ = system.factor(z, omega, amplitude)
        if lu.singular:
            raise NoConvergence("singular Jacobian")
        dz = lu.solve(-R)
        if not np.all(np.isfinite(dz)):
            raise NoConvergence("not finite")
        z = z + dz
        step = relative_step(dz, z)
        if converged(step, prev, tol):
            return Solved(z, it, lu)
        if diverging(step, prev, it):
            raise NoConvergence("diverging")
        prev = step
    raise NoConvergence(f"no convergence in {max_iter} steps")


def newton_bordered(
    system: HBSystem, z: Array, mu: float, which: str, other: float,
    row_z: Array, row_mu: float, target: float,
    tol: float = TOL, max_iter: int = MAX_ITER,
) -> tuple[Solved, float]:  # fmt: skip
    """Solve ``R(z; mu) = 0`` with ``row_z . z + row_mu mu = target`` (the arclength
    condition), ``mu`` the frequency (``which="omega"``, amplitude ``other``) or the
    amplitude (``which="amplitude"``, frequency ``other``)."""
    z = z.copy()
    prev = np.inf
    for it in range(1, max_iter + 1):
        omega, amp = (mu, other) if which == "omega" else (other, mu)
        R = system.residual(z, omega, amp)
        lu, _, _ = system.factor(z, omega, amp)
        if lu.singular:
            raise NoConvergence("singular Jacobian")
        Rmu = system.parameter_derivative(z, omega, amp, 0.0, which)
        g = target - (row_z @ z + row_mu * mu)
        dz, dmu = bordered_solve(
            lu, Rmu[:, None], row_z[None, :], np.array([[row_mu]]), -R, np.array([g])
        )
        if not (np.all(np.isfinite(dz)) and np.isfinite(dmu[0])):
            raise NoConvergence("not finite")
        z = z + dz
        mu = mu + float(dmu[0])
        step = max(relative_step(dz, z), abs(dmu[0]) / max(abs(mu), 1e-300))
        if converged(step, prev, tol):
            return Solved(z, it, lu, Rmu), mu
        if diverging(step, prev, it):
            raise NoConvergence("diverging")
        prev = step
    raise NoConvergence(f"no convergence in {max_iter} steps")
