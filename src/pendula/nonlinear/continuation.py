"""Pseudo-arclength continuation of periodic steady states, in frequency or amplitude.

The branch is followed in the scaled space ``(z / |z|, mu / |mu_end - mu_start|)`` (``z``
the harmonic coefficients, re-scaled at every point so that the step measures a *relative*
change of the response; ``mu`` the frequency or the cart's amplitude). The first predictor
is the tangent (the Jacobian bordered by ``dR/dmu``), every later one the polynomial through
the last (up to :data:`ORDER` + 1) points in arclength, which turns with the branch round a
fold, where the frequency (or amplitude) reverses; the step's direction (the arclength
condition's normal) is the secant through the last two. The corrector is a chord method on
the equations bordered by the arclength condition
(:func:`pendula.nonlinear.newton.newton_bordered`): the factorised Jacobian of an earlier
point is kept while its steps converge fast, so that where the branch is straight a
continuation step costs a few residuals and banded solves, O(n H^2), and the O(n H^3)
factorisation is made only where the branch bends. Steps grow by 1.5 after a fast
convergence (at most :data:`FAST` steps, no new factorisation) and halve after a failure.
A fold is a point where the parameter reaches a local extreme.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from .newton import Linearization, NoConvergence, newton_bordered, newton_fixed
from .system import HBSystem

__all__ = ["Branch", "trace"]

Array = NDArray[np.float64]


@dataclass
class Branch:
    """Points of a traced branch: solutions ``z`` (k, P), their frequency (rad/s) and
    amplitude (m), the direction of travel in the parameter (``d mu / ds`` at the start, the
    secant from the point before at the others: its sign changes after a turning point)
    and the corrector steps each took."""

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
        """Indices of the turning points: where the parameter reaches a local extreme along
        the branch (the fold lies within a step of that point)."""
        d = np.sign(np.asarray(self.direction))
        return np.flatnonzero(d[:-1] * d[1:] < 0)


def _scale(z: Array) -> float:
    return max(float(np.max(np.abs(z))), 1e-300)


#: More corrector steps than this with an old factorisation: factorise at the new point.
SLOW = 8
#: At most this many corrector steps, no new factorisation: the step grows (a chord's
#: steps shrink at least four-fold each, so 7 take a predictor's 1e-6 error well below
#: the tolerance).
FAST = 7
#: The predictor's polynomial degree: through the last ORDER + 1 points.
ORDER = 3


def _tangent(lin: Linearization, zs: float, ms: float) -> tuple[Array, float]:
    """The unit tangent ``(t_z, t_mu)`` in the scaled space from the linearisation ``lin``
    (the start's predictor; later ones come from the points)."""
    tz_s, tmu_s = -lin.y / zs, 1.0 / ms
    norm = float(np.sqrt(tz_s @ tz_s + tmu_s**2))
    return tz_s / norm, tmu_s / norm


def _extrapolation(gaps: list[float], ds: float) -> NDArray[np.float64]:
    """Weights of the last points (the newest last; ``gaps`` the arclengths between them) in
    the polynomial through them at ``ds`` beyond the newest: a predictor whose error is of
    order ``len(gaps) + 1`` in the step (the secant's is second), so that the chord corrector
    needs fewer steps."""
    s = np.concatenate((-np.cumsum(np.asarray(gaps[::-1]))[::-1], [0.0]))
    w = np.ones(s.size)
    for j in range(s.size):
        for m in range(s.size):
            if m != j:
                w[j] *= (ds - s[m]) / (s[j] - s[m])
    return w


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
    lin = Linearization.at(system, z, *pack(mu), which)
    tz, tmu = _tangent(lin, zs, ms)
    if tmu * direction < 0:
        tz, tmu = -tz, -tmu
    br.add(z, *pack(mu), tmu, 0)
    ds = ds_max / 4 if ds0 is None else ds0
    # the last points and the arclengths between them, for the predictor
    hist_z: list[Array] = [z]
    hist_mu: list[float] = [mu]
    gaps: list[float] = []
    for _ in range(max_steps):
        zp = z + ds * tz * zs
        mup = mu + ds * tmu * ms
        if gaps:  # the polynomial through the last (up to) ORDER + 1 points
            wts = _extrapolation(gaps, ds)
            zp = np.sum([wj * zj for wj, zj in zip(wts, hist_z, strict=True)], axis=0)
            mup = float(sum(wj * mj for wj, mj in zip(wts, hist_mu, strict=True)))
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
            sol, mu_new = newton_bordered(system, zp, mup, which, other, row_z, row_mu, target,
                                          lin)  # fmt: skip
        except NoConvergence:
            ds *= 0.5
            if ds < ds_min:
                raise
            continue
        assert sol.lin is not None
        # the secant is the next direction (the old factorisation's tangent would be stale)
        sz, smu = (sol.z - z) / zs, (mu_new - mu) / ms
        norm = float(np.sqrt(sz @ sz + smu**2))
        if norm == 0.0 or float(sz @ tz + smu * tmu) <= 0.0:
            # the corrector landed behind the point (the branch turned by more than a right
            # angle within the step): a shorter step, or the branch would be retraced
            ds *= 0.5
            if ds < ds_min:
                raise NoConvergence("the branch turns back within the smallest step")
            continue
        tz, tmu = sz / norm, smu / norm
        lin = sol.lin
        if sol.iterations > SLOW and sol.refactored == 0:  # factorise at the new point
            try:
                lin = Linearization.at(system, sol.z, *pack(mu_new), which)
            except NoConvergence:  # a singular Jacobian there: keep the old one
                pass
        hist_z, hist_mu, gaps = hist_z[-ORDER:] + [sol.z], hist_mu[-ORDER:] + [mu_new], (
            gaps[-(ORDER - 1) :] if ORDER > 1 else []) + [norm]  # fmt: skip
        z, mu = sol.z, mu_new
        if (mu - mu0) * direction < -ms:  # folded back a whole range's length: give up
            raise NoConvergence(f"the branch turned back past {mu0 - direction * ms:g}")
        zs = _scale(z)
        br.add(z, *pack(mu), tmu, sol.iterations)
        if sol.iterations <= FAST and sol.refactored == 0:
            ds = min(1.5 * ds, ds_max)
        elif sol.iterations > SLOW + 2:
            ds *= 0.7
    if not strict:
        return br
    raise NoConvergence(f"the branch did not reach {end:g} in {max_steps} steps")
