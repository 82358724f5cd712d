"""Nonlinear amplitude responses: the payload's steady state against the cart's amplitude at
one frequency, by harmonic balance and pseudo-arclength continuation in the amplitude.

The branch is traced from the first amplitude to the last
(:mod:`pendula.nonlinear.continuation`, ``which="amplitude"``), through folds: where the
amplitude reverses, the response jumps on a slow increase of the shake (the same solutions a
frequency response at that amplitude finds, met from the other direction). At each point:
the payload's harmonics, its fundamental and total level, the rods' smallest tension and
(chains up to :data:`pendula.nonlinear.floquet.MAX_LINKS` links, or when asked) the
stability from the Floquet multipliers.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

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
    check_samples,
    check_stability,
    check_work,
    point_levels,
    start,
    to_db,
)  # fmt: skip
from .continuation import trace
from .newton import NoConvergence
from .system import HBSystem

__all__ = ["AmplitudeResponse", "nonlinear_amplitude_response"]

Array = NDArray[np.float64]


@dataclass(frozen=True, repr=False)
class AmplitudeResponse(Result):
    """The branch of periodic steady states against the cart's amplitude at one frequency.

    Attributes
    ----------
    frequency, omega : float
        The frequency in ``unit`` and in rad/s.
    amplitudes : ndarray
        The points' cart amplitudes ``A`` (m), ``x = A cos(omega t)``, in the order the
        continuation met them (they reverse after a fold).
    fundamental, total : ndarray
        The payload's level relative to the cart's (ratio; ``*_db`` in dB): the
        fundamental harmonic and the RMS over all harmonics.
    harmonics_payload : ndarray of complex, shape (points, H + 1)
        The payload's horizontal position ``X = Re(sum_k c_k e^{i k omega t})``, m.
    max_multiplier : ndarray
        Largest Floquet multiplier modulus (NaN where not computed).
    stable : ndarray of bool
        ``max_multiplier < 1 + TOL`` (False where not computed: see ``stability_known``).
    folds : ndarray of int
        Point indices of the folds: where the amplitude reaches a local extreme along
        the branch (the turning point lies within a step of them).
    min_tension : ndarray
        Per point, the smallest rod tension over the period and the links relative to its
        static value (1 at rest; at or below 0 the rods would go slack).
    unit, output : str
    harmonics : int
    omega0 : float
    label : str
    states : ndarray, shape (points, unknowns)
        The balance's unknowns at every point (the Fourier coefficients of the angles, the
        rod tensions and the masses' horizontal positions), to restart from or check.
    """

    frequency: float
    omega: float
    amplitudes: Array
    fundamental: Array
    total: Array
    harmonics_payload: NDArray[np.complex128]
    max_multiplier: Array
    stable: NDArray[np.bool_]
    stability_known: bool
    folds: NDArray[np.int64]
    min_tension: Array
    unit: str
    output: str
    harmonics: int
    omega0: float
    label: str = ""
    states: Array = field(default_factory=lambda: np.zeros((0, 0)), repr=False)
    iterations: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, np.int64),
                                          repr=False)  # fmt: skip

    @property
    def fundamental_db(self) -> Array:
        return to_db(self.fundamental)

    @property
    def total_db(self) -> Array:
        return to_db(self.total)

    @property
    def fold_amplitudes(self) -> Array:
        """Cart amplitudes of the folds (the turning points), m."""
        return self.amplitudes[self.folds]

    def __repr__(self) -> str:
        a = self.amplitudes
        return (
            f"AmplitudeResponse(payload {self.output} at {self.frequency:.4g} {self.unit}, "
            f"A {a.min():.3g}..{a.max():.3g} m, {a.size} points, {self.folds.size} folds)"
        )

    def to_xarray(self) -> Any:
        """An :class:`xarray.Dataset` with one ``point`` dimension (``amplitude`` a
        coordinate along it) and ``harmonic``."""
        import xarray as xr

        fold = np.isin(np.arange(self.amplitudes.size), self.folds)
        return xr.Dataset(
            {
                "fundamental_db": ("point", self.fundamental_db, {"units": "dB re cart"}),
                "total_db": ("point", self.total_db, {"units": "dB re cart"}),
                "payload_harmonics": (("point", "harmonic"), self.harmonics_payload,
                                      {"units": "m"}),
                "max_multiplier": ("point", self.max_multiplier, {"units": "1"}),
                "stable": ("point", self.stable),
                "fold": ("point", fold),
                "min_tension": ("point", self.min_tension,
                                {"units": "1", "long_name": "smallest tension / static"}),
            },
            coords={
                "amplitude": ("point", self.amplitudes, {"units": "m"}),
                "harmonic": ("harmonic", np.arange(self.harmonics + 1)),
            },
            attrs={"output": self.output, "harmonics": self.harmonics, "omega0": self.omega0,
                   "label": self.label, "frequency": self.frequency, "omega": self.omega,
                   "frequency_unit": self.unit},
        )  # fmt: skip

    def plot(self, ax: Any = None, *, total: bool = True) -> Any:
        """Level in dB against the cart's amplitude, unstable parts dashed and folds
        marked. Returns the figure."""
        from ..plotting.nonlinear import plot_amplitude_response

        return plot_amplitude_response(self, ax=ax, total=total)


def nonlinear_amplitude_response(
    chain: Any,
    frequency: float,
    amplitudes: ArrayLike,
    harmonics: int = 5,
    unit: str = "rad/s",
    output: str = "acceleration",
    damping: Damping | dict[str, Any] | None = None,
    stability: bool | None = None,
    samples: int | None = None,
) -> AmplitudeResponse:
    """The payload's periodic steady state under ``x = A cos(omega t)`` at one frequency,
    against the cart's amplitude ``A``, through folds.

    Parameters
    ----------
    chain : Chain
        A point-mass chain (the full nonlinear model).
    frequency : float
        The frequency, > 0, in ``unit``.
    amplitudes : array_like
        At least 2 increasing cart amplitudes, m, > 0 and at most the chain's length: the
        branch is traced from the first to the last, with steps no longer than the grid's
        spacing (in the amplitude's share of the arclength).
    harmonics : int
        Harmonics of the balance, 1..60.
    unit : {"rad/s", "hz", "Omega"}
    output : {"acceleration", "position"}
        The payload's horizontal acceleration (or position) over the cart's.
    damping : Damping, dict or None
        Joint dampers and drag (as in :func:`pendula.simulate` with ``nonlinear=True``).
    stability : bool, optional
        Compute the Floquet multipliers of every point (default: for chains of at most
        :data:`pendula.nonlinear.floquet.MAX_LINKS` links).
    samples : int, optional
        AFT samples per period (default ``8 (H + 1)``).

    Examples
    --------
    >>> from pendula import Chain
    >>> c = Chain.uniform(2, mass=1.0, length=0.5, payload=1.0)
    >>> r = nonlinear_amplitude_response(c, 2.5, [1e-5, 1e-4], harmonics=3)
    >>> lin = c.frequency_response([2.5], output="acceleration")
    >>> bool(abs(r.fundamental[0] / abs(lin.response[0, 0]) - 1) < 1e-6)
    True
    """
    check_chain(chain)
    unit = check_unit(unit)
    H = check_harmonics(harmonics)
    output = check_output(output)
    f = v.positive_scalar("frequency", frequency)
    amps = v.positive_array("amplitudes", amplitudes)
    if amps.ndim != 1 or amps.size < 2 or not np.all(np.diff(amps) > 0):
        raise ParameterError("amplitudes", "at least 2 increasing amplitudes > 0 (m)",
                             amps.size)  # fmt: skip
    if amps[-1] > chain.total_length:
        raise ParameterError("amplitudes", f"at most the chain's length ({chain.total_length:g} m)",
                             float(amps[-1]))  # fmt: skip
    d = check_damping(damping, chain.n)
    stab = check_stability(stability, chain)
    samples = check_samples(samples, H)
    check_work(chain.n, H, amps.size - 1, "amplitudes",
               "use fewer amplitudes or harmonics", d)  # fmt: skip
    w = float(to_rad_s(np.array([f]), unit, chain.omega0)[0])
    system = HBSystem.from_chain(chain, d, H, samples)
    ds_max = min(0.05, 1.0 / (amps.size - 1))
    a0, a1 = float(amps[0]), float(amps[-1])
    try:
        first = start(system, w, a0)
        br = trace(system, first.z, a0, a1, "amplitude", w, ds_max=ds_max,
                   max_steps=max(2000, int(40 / ds_max)))  # fmt: skip
    except NoConvergence as exc:
        raise NoConvergence(
            f"harmonic balance at {f:g} {unit}: {exc} (try more harmonics, a smaller "
            "amplitude range or another frequency)"
        ) from None
    top = float(chain.modes().omega[-1]) if stab else 0.0
    harm, fund, tot, mult, stable, taut = point_levels(system, br, output, stab, top)
    return AmplitudeResponse(
        frequency=f, omega=w,
        amplitudes=np.asarray(br.amplitude), fundamental=fund, total=tot,
        harmonics_payload=harm, max_multiplier=mult, stable=stable, stability_known=stab,
        folds=br.folds, min_tension=taut, unit=unit, output=output, harmonics=H,
        omega0=chain.omega0, label=chain.name or "chain",
        states=np.asarray(br.z), iterations=np.asarray(br.iterations),
    )  # fmt: skip
