"""Pseudo-arclength continuation of periodic steady states, in frequency or amplitude.

The branch is followed in the scaled space ``(z / |z|, mu / |mu_end - mu_start|)`` (``z``
the harmonic coefficients, re-scaled at every point so that the step measures a *relative*
change of the response; ``mu`` the frequency or the cart's amplitude). The tangent solves
the Jacobian bordered by the previous tangent, so it turns smoothly round a fold, where the
frequency (or amplitude) reverses; the corrector is Newton on the equations bordered by the
arclength condition (:func:`pendula.nonlinear.newton.newton_bordered`). Steps grow by 1.5
after a fast convergence (at most 3 Newton steps) and halve after a failure. A fold is where
the parameter's component of the tangent changes sign.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from ._banded import bordered_solve
from .newton import NoConvergence, Solved, newton_bordered, newton_fixed
from .system import HBSystem

__all__ = ["Branch", "trace"]

Array = NDArray[np.float64]


@dataclass
class Branch:
    """Points of a traced branch: solutions ``z`` (k, P), their frequency (rad/s) and
    amplitude (m), the sign of ``d mu / ds`` and the Newton steps each took."""

    z: list[Array] = field(default_factory=list)
    omega: list[float] = field(default_factory=list)
    amplitude: list[float] = field(default_factory=list)
    direction: list[float] = field(default_factory=list)
    iterations: list[int] = field(default_factory=list)

    def add(self, z: Array, omega: float, amp: float, d: float, its: int) -> None:
        self.z.append(z)
        self.omega.append(float(omega))
        self.amplitude.append(float(amp))
        self.direction.append(float(d))
        self.iterations.append(int(its))

    @property
    def folds(self) -> NDArray[np.int64]:
        """Indices of the points just before the parameter reverses (a fold between
        point ``i`` and ``i + 1``)."""
        d = np.sign(np.asarray(self.direction))
        return np.flatnonzero(d[:-1] * d[1:] < 0)


def _scale(z: Array) -> float:
    return max(float(np.max(np.abs(z))), 1e-300)


def _tangent(
    system: HBSystem, z: Array, mu: float, which: str, other: float,
    prev: tuple[Array, float] | None, zs: float, ms: float, last: Solved | None = None,
) -> tuple[Array, float]:  # fmt: skip
    """The unit tangent ``(t_z, t_mu)`` in the scaled space; with ``prev`` (the previous
    tangent's arclength row) it continues that one's orientation. ``last``: the corrector's
    final Jacobian, reused (it was evaluated one Newton step, ~1e-12 relative, away)."""
    omega, amp = (mu, other) if which == "omega" else (other, mu)
    if last is not None and last.lu is not None and last.dmu is not None:
        lu, Rmu = last.lu, last.dmu
    else:
        lu, _, _ = system.factor(z, omega, amp)
        Rmu = system.parameter_derivative(z, omega, amp, 0.0, which)
    if prev is None:
        tz, tmu = lu.solve(-Rmu), 1.0
    else:
        x, y = bordered_solve(
            lu, Rmu[:, None], prev[0][None, :], np.array([[prev[1]]]),
            np.zeros(z.size), np.array([1.0]),
        )  # fmt: skip
        tz, tmu = x, float(y[0])
    tz_s, tmu_s = tz / zs, tmu / ms
    norm = float(np.sqrt(tz_s @ tz_s + tmu_s**2))
    return tz_s / norm, tmu_s / norm


def trace(
    system: HBSystem, z0: Array, mu0: float, end: float, which: str, other: float,
    ds_max: float = 0.05, ds0: float | None = None, max_steps: int = 2000,
    ds_min: float = 1e-9, strict: bool = True,
) -> Branch:  # fmt: skip
    """Follow the branch through the converged point ``(z0, mu0)`` until ``mu`` reaches
    ``end`` (the last point is solved at ``end`` exactly). ``which`` names ``mu``
    (``"omega"`` or ``"amplitude"``), ``other`` is the fixed one. After ``max_steps``
    steps short of ``end``: :class:`NoConvergence`, or (``strict=False``) the branch so far."""
    direction = 1.0 if end > mu0 else -1.0
    ms = abs(end - mu0)
    br = Branch()

    def pack(mu: float) -> tuple[float, float]:
        return (mu, other) if which == "omega" else (other, mu)

    z, mu = z0.copy(), float(mu0)
    zs = _scale(z)
    tz, tmu = _tangent(system, z, mu, which, other, None, zs, ms)
    if tmu * direction < 0:
        tz, tmu = -tz, -tmu
    br.add(z, *pack(mu), tmu, 0)
    ds = ds_max / 4 if ds0 is None else ds0
    for _ in range(max_steps):
        zp = z + ds * tz * zs
        mup = mu + ds * tmu * ms
        if (mup - end) * direction >= 0 and tmu * direction > 0:
            frac = (end - mu) / (mup - mu)
            try:
                sol = newton_fixed(system, z + frac * (zp - z), *pack(end))
            except NoConvergence:
                ds *= 0.5
                if ds < ds_min:
                    raise
                continue
            br.add(sol.z, *pack(end), tmu, sol.iterations)
            return br
        row_z, row_mu = tz / zs, tmu / ms
        target = float(row_z @ zp + row_mu * mup)
        try:
            sol, mu_new = newton_bordered(system, zp, mup, which, other, row_z, row_mu, target)
        except NoConvergence:
            ds *= 0.5
            if ds < ds_min:
                raise
            continue
        z, mu = sol.z, mu_new
        if (mu - mu0) * direction < -ms:  # folded back a whole range's length: give up
            raise NoConvergence(f"the branch turned back past {mu0 - direction * ms:g}")
        zs = _scale(z)
        tz, tmu = _tangent(system, z, mu, which, other, (row_z, row_mu), zs, ms, sol)
        br.add(z, *pack(mu), tmu, sol.iterations)
        if sol.iterations <= 3:
            ds = min(1.5 * ds, ds_max)
        elif sol.iterations > 6:
            ds *= 0.7
    if not strict:
        return br
    raise NoConvergence(f"the branch did not reach {end:g} in {max_steps} steps")
