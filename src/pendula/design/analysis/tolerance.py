"""Robustness of a chain to its parts' tolerances, by Monte Carlo.

Every sample draws each link's mass and length from its tolerance (``m_i (1 + t_m xi)``,
``l_i (1 + t_l xi)``, ``xi`` uniform on [-1, 1] or a standard normal truncated at 3 sigma;
the payload is kept). All samples are evaluated together by compiled O(n) kernels on the
beaded string (:mod:`pendula.design._mc_kernels`):

* the payload's acceleration per cart acceleration on a grid over the band (the exact
  elimination of :func:`pendula.frequency_response`), its worst (highest) level in dB, and,
  for an undamped chain, the Sturm counts at the band's ends: a mode inside the band makes
  the worst level infinite;
* the nominal chain's gap edges (the poles around each gap, :func:`pendula.finite_gaps`),
  followed in every sample by bisection on Sturm counts for the same mode numbers.

The most sensitive parameters come from the exact derivatives of the nominal chain (the
adjoint of the O(n) solve for the worst level, eigenvalue derivatives for the gap edges;
:mod:`pendula.design._sensitivity`), or from a linear regression of the samples on the
relative perturbations (``method="regression"``, least squares; it also sees curvature and
works where the nominal worst level is infinite). Both give the change per unit relative
change of a part.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ...core import validate as v
from ...core.errors import ParameterError
from ...core.units import check_memory, check_unit, to_rad_s
from ...model.damping import Damping, as_damping
from ._gaps import gap_edges
from ._mc_kernels import payload_levels
from ._samples import DISTRIBUTIONS, draw_samples
from .tolerance_result import ToleranceAnalysis

if TYPE_CHECKING:  # pragma: no cover
    from ...model.chain import Chain

__all__ = [
    "ToleranceAnalysis", "tolerance_analysis", "check_tolerance", "draw_samples", "DISTRIBUTIONS",
]  # fmt: skip

#: Most samples x links x frequencies one analysis evaluates.
MAX_WORK = 5e10


def check_tolerance(name: str, value: Any, distribution: str = "uniform") -> float:
    """A relative tolerance: >= 0 and below 1 (uniform) or 1/3 (normal, 3-sigma cut)."""
    t = v.nonnegative_scalar(name, value)
    top = 1.0 if distribution == "uniform" else 1.0 / 3.0
    if t >= top:
        raise ParameterError(
            name, f"a relative tolerance from 0 to below {top:.3g} ({distribution})", value
        )
    return t


def tolerance_analysis(
    chain: Chain,
    mass_tol: float = 0.02,
    length_tol: float = 0.01,
    distribution: str = "uniform",
    samples: int = 1000,
    band: tuple[float, float] = (0.0, 0.0),
    unit: str = "hz",
    seed: int = 0,
    damping: Damping | dict[str, Any] | None = None,
    threshold_db: float | None = None,
    points: int = 200,
) -> ToleranceAnalysis:
    """Monte Carlo robustness of ``chain`` to its parts' tolerances over a band.

    Parameters
    ----------
    chain : Chain
        The nominal chain (its payload is kept in every sample).
    mass_tol, length_tol : float
        Relative tolerances: the half-width for ``"uniform"``, the standard deviation for
        ``"normal"`` (truncated at 3 sigma, so below 1/3). Default 2 % and 1 %, as
        ``pendula tolerance``'s.
    distribution : {"uniform", "normal"}
    samples : int
    band : (float, float)
        The band to isolate, ``low < high``, in ``unit``.
    unit : {"hz", "rad/s", "Omega"}
        ``Omega`` uses the nominal chain's ``omega0``.
    seed : int
    damping : Damping, dict or None
        None or drag: compiled kernels over the samples; joint, Rayleigh or modal damping
        loop over :func:`pendula.frequency_response` (slower).
    threshold_db : float, optional
        The spec for the yield: worst payload level over the band at most this, dB.
    points : int
        Frequencies on the grid over the band (ends included).

    Examples
    --------
    >>> from pendula import Chain
    >>> c = Chain.from_ratios(15, mu=0.25, rho=1e3)
    >>> r = tolerance_analysis(c, 0.02, 0.01, samples=200, band=(1.7, 2.6), unit="Omega",
    ...                        threshold_db=-100)
    >>> r.nominal_worst_db < -100, 0.5 < r.yield_fraction <= 1.0
    (True, True)
    """
    from ...model.rigid import require_point_masses

    require_point_masses(chain, "tolerance_analysis")
    from ...model.chain import Chain

    if distribution not in DISTRIBUTIONS:
        raise ParameterError("distribution", "'uniform' or 'normal'", distribution)
    mass_tol = check_tolerance("mass_tol", mass_tol, distribution)
    length_tol = check_tolerance("length_tol", length_tol, distribution)
    samples = v.positive_int("samples", samples)
    points = v.positive_int("points", points, minimum=2)
    unit = check_unit(unit)
    lo, hi = v.pair("band", band, "finite (low, high) with 0 < low < high")
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise ParameterError("band", "finite (low, high) with 0 < low < high", band)
    if threshold_db is not None:
        threshold_db = v.finite_scalar("threshold_db", threshold_db)
    seed = v.seed("seed", seed)
    d = as_damping(damping)
    n = chain.n
    check_memory(8.0 * samples * (4 * n + 3 * points), f"{samples} samples of {n} links")
    if samples * n * points > MAX_WORK:
        raise ParameterError("samples", f"samples x links x points <= {MAX_WORK:.0e}", samples)
    freqs = np.linspace(lo, hi, points)
    w = to_rad_s(freqs, unit, chain.omega0)
    masses, lengths, xm, xl = draw_samples(chain, mass_tol, length_tol, distribution, samples, seed)
    beads = masses.copy()
    beads[:, -1] += chain.payload
    springs = chain.g * np.cumsum(beads[:, ::-1], axis=1)[:, ::-1] / lengths
    fast = d.is_zero or (d.has_drag and not d.has_joints and not (d.alpha or d.beta or d.zeta))
    if fast:
        drag = d.drag_coefficients(n) if d.has_drag else None
        db, counts = payload_levels(springs, beads, drag, w)
        nb_ = payload_levels(chain.linear().springs[None, :], chain.point_masses[None, :], drag, w)
        nominal_db = nb_[0][0]
        nom_modes = 0 if drag is not None else int(nb_[1][0, -1] - nb_[1][0, 0])
        modes = counts[:, -1] - counts[:, 0] if drag is None else np.zeros(samples, np.int64)
    else:
        db = np.empty((samples, points))
        for s in range(samples):
            c = Chain(masses[s], lengths[s], payload=chain.payload, g=chain.g)
            r = c.frequency_response(w, "rad/s", "acceleration", damping=d)
            db[s] = r.db[:, 0]
        nominal_db = chain.frequency_response(w, "rad/s", "acceleration", damping=d).db[:, 0]
        modes = np.zeros(samples, np.int64)
        nom_modes = 0
    i_worst = np.argmax(db, axis=1)
    worst = db[np.arange(samples), i_worst]
    worst = np.where(modes > 0, np.inf, worst)
    nominal_worst = np.inf if nom_modes > 0 else float(np.max(nominal_db))
    gl, gu, nominal_gaps = gap_edges(chain, springs, beads, unit)
    return ToleranceAnalysis(
        mass_tol=mass_tol,
        length_tol=length_tol,
        distribution=distribution,
        band=(lo, hi),
        unit=unit,
        frequencies=freqs,
        worst_db=worst,
        worst_frequency=freqs[i_worst],
        modes_in_band=np.asarray(modes, dtype=np.int64),
        gap_lower=gl,
        gap_upper=gu,
        nominal_worst_db=float(nominal_worst),
        nominal_gaps=nominal_gaps,
        threshold_db=threshold_db,
        masses=masses,
        lengths=lengths,
        xi_mass=xm,
        xi_length=xl,
        seed=seed,
        chain=chain,
        damping=d,
    )
