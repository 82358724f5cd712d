"""The isolation limit: the largest cart amplitude for which the payload stays below a
level over a whole band, from nonlinear steady states.

At a given amplitude the worst level over the band is the largest total level of every
periodic steady state there (every branch of a fold: the chain may sit on any of them),
traced by continuation across the band (:mod:`pendula.nonlinear.response`). The amplitude is
doubled from a small start until the worst level exceeds the threshold, then bisected
(geometrically) until the bracket is narrower than ``rtol``. The chain's nonlinearity
softens its modes, so the worst level need not grow monotonically with amplitude; the search
reports the first failure it brackets, from below.

A fold inside the band counts as a failure too (``folds="fail"``, the default): a slow sweep
up the band follows the branch to the fold and jumps there, to a state the continuation from
the band's lower end has not shown (in the examples' gaps the branch beyond such a fold
climbs out of the gap and into slack rods, ``min_tension < 0``, and does not come back into
the band within thousands of steps). The branch is then traced only up to its first fold
(with a step budget doubled from :data:`CHUNK`), which also keeps a failing amplitude cheap.
``folds="include"`` instead takes every solution on the traced branch, folds and all, into
the worst level. An amplitude whose branch cannot be traced across the band (Newton or the
continuation gives up) counts as a failure: isolation is not shown there (its worst level is
NaN).

With ``stability=True`` an unstable steady state on the branch inside the band (its largest
Floquet multiplier above 1: the chain leaves it) is a failure too, where it first occurs. The
check samples the branch at its continuation points: a tongue of instability narrower than
the steps between them is missed (the rods' tension, swinging at twice the frequency, drives
parametric resonances that can be a few mHz wide: see the guide), so raise ``points`` to
resolve one; the multipliers cost an O(n^3) monodromy per point, for modest chains.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core import validate as v
from ..core.errors import ParameterError
from ..core.results import Result
from ..core.units import check_unit, to_rad_s
from ..model.damping import Damping
from ._setup import (
    check_chain,
    check_damping,
    check_harmonics,
    check_output,
    check_stability,
    check_work,
)  # fmt: skip
from ._setup import start as start_point
from .continuation import Branch, trace
from .newton import NoConvergence
from .response import NonlinearBranch, branch_levels, trace_branch
from .system import HBSystem

__all__ = ["IsolationLimit", "isolation_limit", "CHUNK", "FOLD_RULES"]

Array = NDArray[np.float64]

#: The smallest first step budget while looking for the first fold (then doubled).
CHUNK = 25
#: What a fold inside the band means: a failure (the sweep jumps) or more solutions to count.
FOLD_RULES = ("fail", "include")
#: At most this many continuation steps across the band (as the frequency response's).
MAX_STEPS = 2000


@dataclass(frozen=True, repr=False)
class IsolationLimit(Result):
    """The isolation limit of a chain over a band.

    Attributes
    ----------
    amplitude : float
        Largest cart amplitude found with the payload below ``threshold_db`` over the band
        (m); 0 when even the linear response exceeds it, the search's upper end when it
        never fails there (``failed`` False).
    failed : bool
        Whether a failing amplitude was found.
    failure_amplitude : float
        The smallest amplitude tried that fails (NaN if none), m.
    failure_frequency : float
        Where the level first exceeds the threshold at that amplitude, in ``unit``.
    band : tuple of float
    unit : str
    threshold_db : float
    tried, worst_db, worst_frequency : ndarray
        Every amplitude evaluated (m), its worst level (dB; up to the first fold with
        ``folds="fail"``) and where (``unit``; the fold's frequency where it folded).
    folded : ndarray of bool
        Per amplitude tried, whether its branch folds inside the band.
    folds : str
        The rule for a fold inside the band (``"fail"`` or ``"include"``).
    stability : bool
        Whether an unstable steady state inside the band counted as a failure.
    unstable : ndarray of bool
        Per amplitude tried, whether a point of its branch inside the band (as far as it
        was traced) is unstable (all False without ``stability``).
    cause : ndarray of str
        Per amplitude tried, why it failed: ``"level"`` (above the threshold), ``"fold"``
        (its branch folds inside the band, ``folds="fail"``), ``"unstable"``
        (``stability``), ``"untraced"`` (the branch could not be traced across the band),
        whichever comes first along the branch; ``""`` where it passed.
    """

    amplitude: float
    failed: bool
    failure_amplitude: float
    failure_frequency: float
    band: tuple[float, float]
    unit: str
    threshold_db: float
    output: str
    tried: Array
    worst_db: Array
    worst_frequency: Array
    folded: NDArray[np.bool_]
    folds: str = "fail"
    stability: bool = False
    unstable: NDArray[np.bool_] = field(default_factory=lambda: np.zeros(0, dtype=bool))
    cause: NDArray[np.str_] = field(default_factory=lambda: np.zeros(0, dtype="<U8"))

    @property
    def failure_cause(self) -> str:
        """Why the failing amplitude failed (:attr:`cause`); ``""`` without a failure."""
        hit = self.cause[self.tried == self.failure_amplitude]
        return str(hit[0]) if self.failed and hit.size else ""

    @property
    def failed_at_fold(self) -> bool:
        """Whether the failing amplitude failed by a fold inside the band (not the level)."""
        return self.failure_cause == "fold"

    @property
    def failed_unstable(self) -> bool:
        """Whether the failing amplitude failed by an unstable steady state in the band
        (before its level crossed the threshold or its branch folded)."""
        return self.failure_cause == "unstable"

    def __repr__(self) -> str:
        why = " (a fold)" if self.failed_at_fold else (" (unstable)" if self.failed_unstable
                                                       else "")  # fmt: skip
        where = (
            f", fails at {self.failure_amplitude:.4g} m near {self.failure_frequency:.4g}"
            f" {self.unit}" + why
            if self.failed
            else " (no failure found)"
        )
        return (
            f"IsolationLimit({self.amplitude:.4g} m below {self.threshold_db:g} dB over "
            f"{self.band[0]:g}..{self.band[1]:g} {self.unit}{where})"
        )

    def to_xarray(self) -> Any:
        import xarray as xr

        order = np.argsort(self.tried)
        return xr.Dataset(
            {
                "worst_db": ("amplitude", self.worst_db[order], {"units": "dB re cart"}),
                "worst_frequency": ("amplitude", self.worst_frequency[order],
                                    {"units": self.unit}),
                "folded": ("amplitude", self.folded[order]),
                "unstable": ("amplitude", self.unstable[order]),
                "cause": ("amplitude", self.cause[order]),
            },
            coords={"amplitude": ("amplitude", self.tried[order], {"units": "m"})},
            attrs={"limit_m": self.amplitude, "threshold_db": self.threshold_db,
                   "band": list(self.band), "frequency_unit": self.unit,
                   "output": self.output, "failed": self.failed, "folds": self.folds,
                   "stability": self.stability},
        )  # fmt: skip

    def plot(self, ax: Any = None) -> Any:
        """The worst level in the band against the cart's amplitude. Returns the figure."""
        from ..plotting.nonlinear import plot_isolation_limit

        return plot_isolation_limit(self, ax=ax)


def isolation_limit(
    chain: Any,
    band: tuple[float, float],
    threshold_db: float,
    unit: str = "rad/s",
    harmonics: int = 5,
    damping: Damping | dict[str, Any] | None = None,
    output: str = "acceleration",
    start: float | None = None,
    stop: float | None = None,
    rtol: float = 0.02,
    points: int = 40,
    folds: str = "fail",
    stability: bool = False,
) -> IsolationLimit:
    """The largest cart amplitude with the payload below ``threshold_db`` over ``band``.

    Parameters
    ----------
    chain : Chain
    band : (low, high)
        The band, in ``unit``, ``0 < low < high``.
    threshold_db : float
        The level (total, dB re the cart) the payload must stay below.
    unit : {"rad/s", "hz", "Omega"}
    harmonics : int
    damping : Damping, dict or None
        Joint dampers and drag.
    output : {"acceleration", "position"}
    start, stop : float, optional
        The search's amplitudes, m (default: ``1e-6`` and ``0.5`` times the chain's
        length).
    rtol : float
        Relative width of the final bracket, in (0, 1).
    points : int
        Continuation steps across the band at least (the step bound), >= 2.
    folds : {"fail", "include"}
        A fold of the branch inside the band is a failure (the default: a sweep jumps
        there), or its other solutions count in the worst level.
    stability : bool
        Also count an unstable steady state inside the band as a failure (sampled at the
        branch's points: a narrower tongue of instability is missed; see above).

    Examples
    --------
    >>> from pendula import Chain, Damping
    >>> c = Chain.uniform(1, mass=1.0, length=1.0)
    >>> # below its resonance (3.13 rad/s) a 1 m pendulum amplifies the cart 2-5 times; how
    >>> # large a shake keeps it under 20 dB (10 times) over 2-2.88 rad/s?
    >>> r = isolation_limit(c, (2.0, 2.88), 20.0, harmonics=3, damping=Damping(drag=0.1),
    ...                     start=1e-2, rtol=0.1, points=20)
    >>> r.failed and 0.05 < r.amplitude < r.failure_amplitude < 0.2
    True
    """
    check_chain(chain)
    unit = check_unit(unit)
    H = check_harmonics(harmonics)
    output = check_output(output)
    try:
        lo, hi = (float(b) for b in band)
    except (TypeError, ValueError):
        raise ParameterError("band", "two frequencies (low, high)", band) from None
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise ParameterError("band", "two finite frequencies with 0 < low < high", band)
    thr = v.finite_scalar("threshold_db", threshold_db)
    d = check_damping(damping, chain.n)
    a0 = 1e-6 * chain.total_length if start is None else v.positive_scalar("start", start)
    a1 = 0.5 * chain.total_length if stop is None else v.positive_scalar("stop", stop)
    if not a0 < a1 <= chain.total_length:
        raise ParameterError("stop", f"above start and at most the chain's length "
                             f"({chain.total_length:g} m)", a1)  # fmt: skip
    rt = v.positive_scalar("rtol", rtol)
    if rt >= 1:
        raise ParameterError("rtol", "in (0, 1)", rtol)
    npts = v.positive_int("points", points, minimum=2)
    if folds not in FOLD_RULES:
        raise ParameterError("folds", "'fail' or 'include'", folds)
    stab = check_stability(stability, chain, auto=False)
    # doubling from start to stop, then bisection to rtol: branches of npts steps each
    traces = 1 + np.log2(a1 / a0) + np.log2(max(2.0, np.log(2.0) / rt))
    check_work(chain.n, H, traces * npts, "points", "use fewer points or harmonics", d)
    w_lo, w_hi = (float(x) for x in to_rad_s([lo, hi], unit, chain.omega0))
    system = HBSystem.from_chain(chain, d, H)
    top = float(chain.modes().omega[-1]) if stab else 0.0
    tried: list[float] = []
    worst: list[float] = []
    where: list[float] = []
    folded: list[bool] = []
    unstable: list[bool] = []
    cause: list[str] = []

    def level(a: float) -> tuple[float, float]:
        try:
            if folds == "fail":
                b = _up_to_fold(system, w_lo, w_hi, a, 1.0 / npts, output, unit, chain.omega0,
                                stab, top)  # fmt: skip
            else:
                b = trace_branch(system, w_lo, w_hi, a, 1.0 / npts, output, unit,
                                 chain.omega0, stab, top)  # fmt: skip
        except NoConvergence:  # not traced across the band: isolation not shown, a failure
            tried.append(a)
            worst.append(np.nan)
            where.append(np.nan)
            folded.append(False)
            unstable.append(False)
            cause.append("untraced")
            return np.inf, np.nan
        inside = (b.omega >= w_lo * (1 - 1e-12)) & (b.omega <= w_hi * (1 + 1e-12))
        tot = np.where(inside, b.total_db, -np.inf)
        k = int(np.argmax(tot))
        # where it first exceeds the threshold along the branch (else the worst point)
        over = np.flatnonzero(tot > thr)
        first = int(over[0]) if over.size else k
        fold = b.folds.size > 0
        bad = np.flatnonzero(inside & ~b.stable) if stab else np.zeros(0, dtype=int)
        tried.append(a)
        worst.append(float(tot[k]))
        folded.append(fold)
        unstable.append(bad.size > 0)
        jump = fold and folds == "fail"
        if (bad.size and (not over.size or bad[0] < first)
                and not (jump and b.folds[0] <= bad[0])):  # fmt: skip
            # the chain leaves an unstable state: fails there, before any level or jump
            where.append(float(b.frequencies[bad[0]]))
            cause.append("unstable")
            return np.inf, where[-1]
        if fold and folds == "fail" and not over.size:  # jumps at the fold: fails there
            where.append(float(b.frequencies[b.folds[0]]))
            cause.append("fold")
            return np.inf, where[-1]
        where.append(float(b.frequencies[first]))
        cause.append("level" if tot[k] > thr else "")
        return float(tot[k]), float(b.frequencies[first])

    ok, fail = None, None
    a = a0
    while a <= a1 * (1 + 1e-12):
        lev, _ = level(a)
        if lev > thr:
            fail = a
            break
        ok = a
        a = min(2 * a, a1) if a < a1 else 2 * a1
    if fail is None:
        return _result(a1, False, np.nan, np.nan, lo, hi, unit, thr, output, tried, worst, where,
                       folded, folds, stab, unstable, cause)  # fmt: skip
    if ok is None:
        return _result(0.0, True, fail, where[-1], lo, hi, unit, thr, output, tried, worst, where,
                       folded, folds, stab, unstable, cause)  # fmt: skip
    while fail / ok > 1 + rt:
        mid = float(np.sqrt(ok * fail))
        lev, _ = level(mid)
        if lev > thr:
            fail = mid
        else:
            ok = mid
    k = tried.index(fail)
    return _result(ok, True, fail, where[k], lo, hi, unit, thr, output, tried, worst, where,
                   folded, folds, stab, unstable, cause)  # fmt: skip


def _result(amp: float, failed: bool, fa: float, ff: float, lo: float, hi: float, unit: str,
            thr: float, output: str, tried: list[float], worst: list[float],
            where: list[float], folded: list[bool], folds: str, stability: bool,
            unstable: list[bool], cause: list[str]) -> IsolationLimit:  # fmt: skip
    return IsolationLimit(
        amplitude=float(amp), failed=failed, failure_amplitude=float(fa),
        failure_frequency=float(ff), band=(lo, hi), unit=unit, threshold_db=thr,
        output=output, tried=np.asarray(tried), worst_db=np.asarray(worst),
        worst_frequency=np.asarray(where), folded=np.asarray(folded, dtype=bool), folds=folds,
        stability=stability, unstable=np.asarray(unstable, dtype=bool),
        cause=np.asarray(cause, dtype="<U8"),
    )  # fmt: skip


def _up_to_fold(
    system: HBSystem, w_lo: float, w_hi: float, amplitude: float, ds_max: float, output: str,
    unit: str, omega0: float, stability: bool = False, top: float = 0.0,
) -> NonlinearBranch:  # fmt: skip
    """The branch from ``w_lo`` towards ``w_hi`` up to the point after its first fold, else
    across the band. Traced with a step budget doubled from :data:`CHUNK` (each run retraces
    the same path from the start: a restart midway would rescale the frequency's share of
    the arclength to the rest of the band), so a fold costs at most twice its steps
    beyond the first budget."""
    first = start_point(system, w_lo, amplitude)
    # a crossing takes at least 1 / ds_max steps (the frequency's share of a step is at most
    # ds_max of the band): a budget of three times that crosses most bands at once
    steps = max(CHUNK, int(3 / ds_max))
    while True:
        br = trace(system, first.z, w_lo, w_hi, "omega", amplitude, ds_max=ds_max,
                   max_steps=steps, strict=False)  # fmt: skip
        if br.folds.size:
            keep = int(br.folds[0]) + 2
            cut = Branch(z=br.z[:keep], omega=br.omega[:keep], amplitude=br.amplitude[:keep],
                         direction=br.direction[:keep],
                         iterations=br.iterations[:keep])  # fmt: skip
            return branch_levels(system, cut, amplitude, output, unit, omega0, stability, top)
        if br.omega[-1] == w_hi:
            return branch_levels(system, br, amplitude, output, unit, omega0, stability, top)
        if steps >= MAX_STEPS:
            raise NoConvergence(f"the branch did not reach {w_hi:g} in {MAX_STEPS} steps")
        steps = min(2 * steps, MAX_STEPS)
