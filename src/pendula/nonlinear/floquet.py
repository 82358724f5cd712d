"""Stability of a periodic steady state: Floquet multipliers of the monodromy matrix.

The state at ``t = 0`` (angles and rates) is read off the harmonic-balance solution; the
full nonlinear equations and their variational equations are integrated over one period
(:mod:`pendula.nonlinear._floquet_jit`, RK4 with at most ``STEP_PHASE`` rad of the chain's
highest frequency per step, so the monodromy's error is about ``STEP_PHASE^4 / 120`` per
radian of that frequency: undamped multipliers stay on the unit circle to 4e-9, measured).
The orbit is stable when every multiplier lies inside the unit circle: ``max |mu| < 1 +
TOL``. With no damping the multipliers of a stable orbit lie on the circle, within the
integration's error, so ``TOL`` (``1e-6``) sits two orders above that error and far below
the growth of an unstable branch next to a fold (``|mu| - 1`` of order the damping ratio
times 2 pi). Cost ``O(n^2)`` per step (one right-hand side per column): used up to
:data:`MAX_LINKS` links.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from .system import HBSystem

__all__ = ["multipliers", "is_stable", "MAX_LINKS", "TOL"]

Array = NDArray[np.float64]

#: Largest chain whose stability is computed by default (the monodromy costs O(n^2)).
MAX_LINKS = 40
#: A multiplier beyond ``1 + TOL`` in modulus makes the orbit unstable.
TOL = 1e-6
#: Phase of the highest natural frequency per RK4 step, rad.
STEP_PHASE = 0.02


def initial_state(system: HBSystem, z: Array, omega: float) -> Array:
    """``(phi(0), phi'(0))`` of the solution ``z``."""
    phi, _, _ = system.split(z)
    N = system.N
    k = np.arange(1, system.basis.harmonics + 1)
    p0 = phi[:, 0] + phi[:, 1:N:2].sum(axis=1)
    v0 = omega * (phi[:, 2:N:2] * k).sum(axis=1)
    return np.concatenate((p0, v0))


def multipliers(
    system: HBSystem, z: Array, omega: float, amplitude: float, top: float
) -> NDArray[np.complex128]:
    """Floquet multipliers of the solution ``z`` (``top``: the chain's highest natural
    frequency, rad/s, which sets the step)."""
    from ._floquet_jit import monodromy

    p = system.params
    period = 2 * np.pi / omega
    steps = int(max(400, np.ceil(max(top, omega) * period / STEP_PHASE)))
    y0 = initial_state(system, z, omega)
    _, Phi = monodromy(y0, float(omega), float(amplitude), steps, p.m, p.l, p.g, p.joints,
                       p.drag, 1e-6)  # fmt: skip
    return np.linalg.eigvals(Phi)


def is_stable(mults: NDArray[np.complex128]) -> bool:
    """Every multiplier inside the unit circle (within :data:`TOL`)."""
    return bool(np.max(np.abs(mults)) < 1.0 + TOL)
