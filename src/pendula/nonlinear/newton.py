"""Newton's method on the harmonic-balance equations, plain and bordered (internal).

Each step of :func:`newton_fixed` assembles the block-banded Jacobian, factorises it
(O(n H^3)) and solves. The continuation's corrector (:func:`newton_bordered`) is a chord
method: it keeps a factorised Jacobian (a :class:`Linearization`, with ``dR/dmu`` and
``J^-1 dR/dmu`` solved once) from an earlier point of the branch for as long as the steps
shrink by :data:`RATE` or faster, and re-factorises at the current iterate when they do not:
a step then costs a residual and one banded solve (O(n H^2)), the factorisation is made
only where the branch has turned. Extra unknowns (the continuation parameter, an unfolding
parameter) border the Jacobian (:func:`pendula.nonlinear._banded.bordered_solve`).
Convergence: the scaled step below ``tol`` times the scaled solution's size; the test is on
the step, which Newton's quadratic convergence (or a chord's rate of at most
:data:`RATE`: the error left is at most ``RATE / (1 - RATE)`` of the step) makes an upper
bound of the remaining error.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..core.errors import PendulaError
from ._banded import Factors
from .system import HBSystem

__all__ = [
    "Linearization",
    "NoConvergence",
    "newton_fixed",
    "newton_bordered",
    "converged",
    "relative_step",
    "TOL",
    "MAX_ITER",
    "NOISE",
    "RATE",
]

Array = NDArray[np.float64]

#: Relative size of the last Newton step at convergence.
TOL = 1e-12
#: Newton steps before giving up (a continuation then shortens its step).
MAX_ITER = 25
#: A chord step must be at most this fraction of the one before, else the Jacobian is
#: factorised afresh at the current iterate.
RATE = 0.25
#: Fresh factorisations one corrector may make before it gives up (the continuation then
#: shortens its step).
MAX_REFACTOR = 4


class NoConvergence(PendulaError):
    """Newton did not converge (continuation shortens its step; what reaches the user is
    one line naming the amplitude, like a refused input)."""


@dataclass
class Linearization:
    """The factorised Jacobian at one point, ``dR/dmu`` there and ``J^-1 dR/dmu``: every
    bordered solve with it costs one banded solve."""

    lu: Factors
    dmu: Array
    y: Array

    @classmethod
    def at(cls, system: HBSystem, z: Array, omega: float, amplitude: float, which: str
           ) -> Linearization:  # fmt: skip
        lu = system.factor(z, omega, amplitude)
        if lu.singular:
            raise NoConvergence("singular Jacobian")
        dmu = system.parameter_derivative(z, omega, amplitude, 0.0, which)
        return cls(lu, dmu, lu.solve(dmu))

    def bordered(self, row_z: Array, row_mu: float, f: Array, g: float) -> tuple[Array, float]:
        """Solve ``[[J, dR/dmu], [row_z, row_mu]] [x, y] = [f, g]``."""
        x0 = self.lu.solve(f)
        schur = row_mu - float(row_z @ self.y)
        y = (g - float(row_z @ x0)) / schur
        return x0 - self.y * y, y


@dataclass
class Solved:
    """A converged solution and the number of Newton steps it took."""

    z: Array
    iterations: int
    lin: Linearization | None = None  # the corrector's last linearisation
    refactored: int = 0  # fresh factorisations the corrector made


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
        lu = system.factor(z, omega, amplitude)
        if lu.singular:
            raise NoConvergence("singular Jacobian")
        dz = lu.solve(-R)
        if not np.all(np.isfinite(dz)):
            raise NoConvergence("not finite")
        z = z + dz
        step = relative_step(dz, z)
        if converged(step, prev, tol):
            return Solved(z, it)
        if diverging(step, prev, it):
            raise NoConvergence("diverging")
        prev = step
    raise NoConvergence(f"no convergence in {max_iter} steps")


def newton_bordered(
    system: HBSystem, z: Array, mu: float, which: str, other: float,
    row_z: Array, row_mu: float, target: float, lin: Linearization | None = None,
    tol: float = TOL, max_iter: int = MAX_ITER,
) -> tuple[Solved, float]:  # fmt: skip
    """Solve ``R(z; mu) = 0`` with ``row_z . z + row_mu mu = target`` (the arclength
    condition), ``mu`` the frequency (``which="omega"``, amplitude ``other``) or the
    amplitude (``which="amplitude"``, frequency ``other``), by chord steps with ``lin`` (a
    linearisation at a nearby point; factorised here at ``z`` when None), factorised
    afresh at the iterate whenever a step does not shrink by :data:`RATE`."""
    z = z.copy()

    def pack(m: float) -> tuple[float, float]:
        return (m, other) if which == "omega" else (other, m)

    refactored = 0
    if lin is None:
        lin, refactored = Linearization.at(system, z, *pack(mu), which), 1
    fresh = refactored > 0  # lin was made at an iterate of this solve
    prev = np.inf
    for it in range(1, max_iter + 1):
        R = system.residual(z, *pack(mu))
        g = target - float(row_z @ z + row_mu * mu)
        dz, dmu = lin.bordered(row_z, row_mu, -R, g)
        if not (np.all(np.isfinite(dz)) and np.isfinite(dmu)):
            raise NoConvergence("not finite")
        z = z + dz
        mu = mu + dmu
        step = max(relative_step(dz, z), abs(dmu) / max(abs(mu), 1e-300))
        # a chord converges linearly, at a rate of at most RATE (slower steps renew the
        # factorisation below), so the error left after this step is at most
        # RATE / (1 - RATE) of it. The rate is the admissible worst, not the one measured:
        # a measured ratio of two steps can be small by accident while a slower component
        # of the error remains (the review's reproducer: 4e-11 left, 40 tol)
        done = step * RATE / (1.0 - RATE) <= tol
        if done or (fresh and converged(step, prev, tol)):
            return Solved(z, it, lin, refactored), mu
        slow = step > RATE * prev
        if slow and fresh and diverging(step, prev, it):
            raise NoConvergence("diverging")
        if slow:
            if refactored >= MAX_REFACTOR:
                raise NoConvergence("the corrector does not converge")
            lin = Linearization.at(system, z, *pack(mu), which)
            refactored += 1
            fresh = True
            prev = np.inf
            continue
        prev = step
    raise NoConvergence(f"no convergence in {max_iter} steps")
