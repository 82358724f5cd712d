"""Nonlinear frequency responses: the payload's level against frequency at several cart
amplitudes, by harmonic balance and pseudo-arclength continuation.

At each amplitude the branch of periodic steady states is traced from the first frequency to
the last (:mod:`pendula.nonlinear.continuation`), through folds; the points are where the
continuation put them (at least as dense as the requested grid's spacing in the frequency's
share of the arclength). At each point: the payload's harmonics, its fundamental and total
level, and (chains up to :data:`pendula.nonlinear.floquet.MAX_LINKS` links, or when asked)
the stability from the Floquet multipliers.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.errors import ParameterError
from ..core.results import Result
from ..core.units import check_unit, from_rad_s, to_rad_s
from ..model.damping import Damping
from ._setup import (
    check_chain,
    check_damping,
    check_harmonics,
    check_output,
    check_samples,
    check_stability,
    check_work,
    point_levels,
    start,
    to_db,
)  # fmt: skip
from .continuation import Branch, trace
from .newton import NoConvergence
from .system import HBSystem

__all__ = ["NonlinearBranch", "NonlinearResponse", "nonlinear_frequency_response"]

Array = NDArray[np.float64]


@dataclass(frozen=True, repr=False)
class NonlinearBranch:
    """The branch of periodic steady states at one cart amplitude.

    Attributes
    ----------
    amplitude : float
        The cart's amplitude ``A`` (m), ``x = A cos(omega t)``.
    frequencies, omega : ndarray
        The points' frequencies in the response's unit and in rad/s.
    fundamental, total : ndarray
        The payload's level relative to the cart's (ratio; ``*_db`` in dB): the
        fundamental harmonic and the RMS over all harmonics.
    harmonics : ndarray of complex, shape (points, H + 1)
        The payload's horizontal position ``X = Re(sum_k c_k e^{i k omega t})``, m.
    max_multiplier : ndarray
        Largest Floquet multiplier modulus (NaN where not computed).
    stable : ndarray of bool
        ``max_multiplier < 1 + TOL`` (False where not computed: see ``stability_known``).
    folds : ndarray of int
        Point indices of the folds: where the frequency reaches a local extreme along
        the branch (the turning point lies within a step of them).
    min_tension : ndarray
        Per point, the smallest rod tension over the period and the links relative to its
        static value ``g S_i``: 1 at rest; at or below 0 a real chain goes slack and this
        model of rigid rods no longer applies.
    """

    amplitude: float
    frequencies: Array
    omega: Array
    fundamental: Array
    total: Array
    harmonics: NDArray[np.complex128]
    max_multiplier: Array
    stable: NDArray[np.bool_]
    stability_known: bool
    folds: NDArray[np.int64]
    min_tension: Array
    iterations: NDArray[np.int64] = field(repr=False)

    @property
    def fundamental_db(self) -> Array:
        return to_db(self.fundamental)

    @property
    def total_db(self) -> Array:
        return to_db(self.total)

    @property
    def fold_frequencies(self) -> Array:
        """Frequencies of the folds (the turning points), in the response's unit."""
        return self.frequencies[self.folds]


@dataclass(frozen=True, repr=False)
class NonlinearResponse(Result):
    """Nonlinear frequency responses of the payload at several cart amplitudes.

    Attributes
    ----------
    branches : tuple of NonlinearBranch
        One per amplitude, in the order given.
    unit : str
        Frequency unit of the branches' ``frequencies``.
    output : str
        ``"acceleration"`` (the payload's horizontal acceleration over the cart's) or
        ``"position"`` (displacement over the cart's).
    harmonics : int
    omega0 : float
    label : str
    """

    branches: tuple[NonlinearBranch, ...]
    unit: str
    output: str
    harmonics: int
    omega0: float
    label: str = ""

    @property
    def amplitudes(self) -> Array:
        """The cart amplitudes, m."""
        return np.array([b.amplitude for b in self.branches])

    def worst(self, low: float, high: float) -> tuple[Array, Array]:
        """Per amplitude, the largest total level (ratio) over ``[low, high]`` (in ``unit``)
        on every solution there (all branches of a fold), and its frequency."""
        lv, fr = [], []
        for b in self.branches:
            inside = (b.frequencies >= low) & (b.frequencies <= high)
            if not inside.any():
                lv.append(np.nan)
                fr.append(np.nan)
                continue
            k = int(np.argmax(np.where(inside, b.total, -np.inf)))
            lv.append(b.total[k])
            fr.append(b.frequencies[k])
        return np.asarray(lv), np.asarray(fr)

    def __repr__(self) -> str:
        amps = ", ".join(f"{a:.3g}" for a in self.amplitudes)
        folds = sum(b.folds.size for b in self.branches)
        return (
            f"NonlinearResponse(payload {self.output}, amplitudes [{amps}] m, "
            f"{self.harmonics} harmonics, {folds} folds)"
        )

    def to_xarray(self) -> Any:
        """An :class:`xarray.Dataset` with one ``point`` dimension (all branches one after
        the other, ``amplitude`` a coordinate along it) and ``harmonic``."""
        import xarray as xr

        cat = np.concatenate
        br = self.branches
        amp = cat([np.full(b.omega.size, b.amplitude) for b in br])
        fold = cat([np.isin(np.arange(b.omega.size), b.folds) for b in br])
        return xr.Dataset(
            {
                "omega": ("point", cat([b.omega for b in br]), {"units": "rad/s"}),
                "fundamental_db": ("point", cat([b.fundamental_db for b in br]),
                                   {"units": "dB re cart"}),
                "total_db": ("point", cat([b.total_db for b in br]), {"units": "dB re cart"}),
                "payload_harmonics": (("point", "harmonic"), cat([b.harmonics for b in br]),
                                      {"units": "m"}),
                "max_multiplier": ("point", cat([b.max_multiplier for b in br]), {"units": "1"}),
                "stable": ("point", cat([b.stable for b in br])),
                "fold": ("point", fold),
                "min_tension": ("point", cat([b.min_tension for b in br]),
                                {"units": "1", "long_name": "smallest tension / static"}),
            },
            coords={
                "frequency": ("point", cat([b.frequencies for b in br]), {"units": self.unit}),
                "amplitude": ("point", amp, {"units": "m"}),
                "harmonic": ("harmonic", np.arange(self.harmonics + 1)),
            },
            attrs={"output": self.output, "harmonics": self.harmonics, "omega0": self.omega0,
                   "label": self.label, "frequency_unit": self.unit},
        )  # fmt: skip

    def plot(self, ax: Any = None, *, total: bool = True) -> Any:
        """Level in dB against frequency, one curve per amplitude, unstable parts dashed
        and folds marked. Returns the figure."""
        from ..plotting.nonlinear import plot_nonlinear_response

        return plot_nonlinear_response(self, ax=ax, total=total)


def trace_branch(
    system: HBSystem, w_lo: float, w_hi: float, amplitude: float, ds_max: float,
    output: str, unit: str, omega0: float, stability: bool, top: float,
) -> NonlinearBranch:  # fmt: skip
    """One amplitude's branch from ``w_lo`` to ``w_hi`` (rad/s)."""
    try:
        first = start(system, w_lo, amplitude)
        br = trace(system, first.z, w_lo, w_hi, "omega", amplitude, ds_max=ds_max,
                   max_steps=max(2000, int(40 / ds_max)))  # fmt: skip
    except NoConvergence as exc:
        raise NoConvergence(
            f"harmonic balance at cart amplitude {amplitude:g} m: {exc} (try more harmonics, "
            "a smaller amplitude or a narrower range)"
        ) from None
    return branch_levels(system, br, amplitude, output, unit, omega0, stability, top)


def branch_levels(
    system: HBSystem, br: Branch, amplitude: float, output: str, unit: str, omega0: float,
    stability: bool, top: float,
) -> NonlinearBranch:  # fmt: skip
    """The payload's levels, the tensions and (``stability``) the multipliers of the points
    of a traced branch at a fixed amplitude."""
    harm, fund, tot, mult, stable, taut = point_levels(system, br, output, stability, top)
    w = np.asarray(br.omega)
    return NonlinearBranch(
        amplitude=float(amplitude), frequencies=from_rad_s(w, unit, omega0), omega=w,
        fundamental=fund, total=tot, harmonics=harm, max_multiplier=mult,
        stable=stable, stability_known=stability, folds=br.folds, min_tension=taut,
        iterations=np.asarray(br.iterations),
    )  # fmt: skip


def nonlinear_frequency_response(
    chain: Any,
    frequencies: ArrayLike,
    amplitudes: ArrayLike,
    harmonics: int = 5,
    unit: str = "rad/s",
    output: str = "acceleration",
    damping: Damping | dict[str, Any] | None = None,
    stability: bool | None = None,
    samples: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> NonlinearResponse:
    """The payload's periodic steady state under ``x = A cos(omega t)`` for each amplitude.

    Parameters
    ----------
    chain : Chain
        A point-mass chain (the full nonlinear model: large swings, tensions that vary).
    frequencies : array_like
        At least 2 increasing frequencies > 0 in ``unit``: each branch is traced from the
        first to the last, with steps no longer than the grid's spacing.
    amplitudes : array_like
        Cart amplitudes, m, > 0.
    harmonics : int
        Harmonics of the balance, 1..60 (odd and even: drag and asymmetric chains make
        even ones).
    unit : {"rad/s", "hz", "Omega"}
    output : {"acceleration", "position"}
        The payload's horizontal acceleration (or position) over the cart's.
    damping : Damping, dict or None
        Joint dampers and drag (as in :func:`pendula.simulate` with ``nonlinear=True``).
    stability : bool, optional
        Compute the Floquet multipliers of every point (default: for chains of at most
        :data:`pendula.nonlinear.floquet.MAX_LINKS` links; the monodromy costs
        ``O(n^2)`` per time step).
    samples : int, optional
        AFT samples per period (default ``8 (H + 1)``).
    progress : callable(done, total), optional
        Called after each amplitude.

    Examples
    --------
    >>> import numpy as np
    >>> from pendula import Chain
    >>> c = Chain.uniform(2, mass=1.0, length=0.5, payload=1.0)
    >>> r = nonlinear_frequency_response(c, [2.0, 2.5], [1e-4], harmonics=3)
    >>> lin = c.frequency_response([2.5], output="acceleration")
    >>> bool(abs(r.branches[0].fundamental[-1] / abs(lin.response[0, 0]) - 1) < 1e-6)
    True
    """
    check_chain(chain)
    unit = check_unit(unit)
    H = check_harmonics(harmonics)
    output = check_output(output)
    f = v.frequencies("frequencies", frequencies)
    if f.size < 2 or not np.all(np.diff(f) > 0) or f[0] <= 0:
        raise ParameterError("frequencies", "at least 2 increasing frequencies > 0", f.size)
    amps = v.positive_array("amplitudes", amplitudes)
    if np.any(amps > chain.total_length):
        raise ParameterError("amplitudes", f"at most the chain's length ({chain.total_length:g} m)",
                             float(amps.max()))  # fmt: skip
    d = check_damping(damping, chain.n)
    stab = check_stability(stability, chain)
    samples = check_samples(samples, H)
    # each amplitude's branch takes at least one continuation step per frequency interval
    check_work(chain.n, H, amps.size * (f.size - 1), "frequencies",
               "use fewer frequencies, amplitudes or harmonics", d)  # fmt: skip
    w = to_rad_s(f, unit, chain.omega0)
    system = HBSystem.from_chain(chain, d, H, samples)
    ds_max = min(0.05, 1.0 / (f.size - 1))
    top = float(chain.modes().omega[-1]) if stab else 0.0
    out = []
    for i, a in enumerate(amps):
        out.append(trace_branch(system, float(w[0]), float(w[-1]), float(a), ds_max, output,
                                unit, chain.omega0, stab, top))  # fmt: skip
        if progress:
            progress(i + 1, amps.size)
    return NonlinearResponse(
        branches=tuple(out),
        unit=unit,
        output=output,
        harmonics=H,
        omega0=chain.omega0,
        label=chain.name or "chain",
    )
