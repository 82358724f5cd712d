"""Independent verification of a design: the exact FRF of :mod:`pendula.frequency` on a
fine grid (not the optimiser's), and every constraint of the spec with its activity."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize_scalar

from ..model.chain import Chain
from .problem import modes_rad_s
from .result import Constraint
from .spec import DesignSpec

__all__ = ["verify_worst", "constraint_report", "modes_in_band", "frequency_margin"]

Arr = NDArray[Any]


def _frf_db(spec: DesignSpec, chain: Chain, omegas: Arr) -> Arr:
    r = chain.frequency_response(
        omegas, output="acceleration", masses=spec.mass_index(chain.n) + 1,
        damping=spec.damping_for(chain.n),
    )  # fmt: skip
    return np.asarray(r.db[:, 0])


def verify_worst(spec: DesignSpec, chain: Chain, points: int = 1501) -> tuple[float, float]:
    """The worst level (dB) over the band by the exact FRF of :mod:`pendula.frequency` on a
    fine log grid, its maximum refined by a bounded search; and where (rad/s)."""
    lo, hi = spec.band_rad_s
    w = np.geomspace(lo, hi, points)
    db = _frf_db(spec, chain, w)
    i = int(np.argmax(db))
    best_w, best = float(w[i]), float(db[i])
    if 0 < i < points - 1:
        res = minimize_scalar(
            lambda x: -_frf_db(spec, chain, np.array([np.exp(x)]))[0],
            bounds=(np.log(w[i - 1]), np.log(w[i + 1])), method="bounded",
            options={"xatol": 1e-10},
        )  # fmt: skip
        if -res.fun > best:
            best, best_w = float(-res.fun), float(np.exp(res.x))
    return best, best_w


def modes_in_band(spec: DesignSpec, chain: Chain) -> int:
    """Natural frequencies of the undamped chain inside the band (Sturm counts)."""
    lo, hi = spec.band_rad_s
    return int(chain.sturm_count(hi) - chain.sturm_count(lo))


def constraint_report(spec: DesignSpec, chain: Chain, tol: float = 1e-3) -> tuple[Constraint, ...]:
    """Every constraint of ``spec`` on ``chain``: value, limit, whether it holds and binds."""
    out: list[Constraint] = []
    lo_m, hi_m = spec.mass_bounds
    lo_l, hi_l = spec.length_bounds
    eps = 1e-9
    for name, vals, lo, hi, unit in (
        ("mass", chain.masses, lo_m, hi_m, "kg"),
        ("length", chain.lengths, lo_l, hi_l, "m"),
    ):
        for i, x in enumerate(vals):
            x = float(x)
            ok = lo * (1 - eps) <= x <= hi * (1 + eps)
            if abs(x / lo - 1) < tol:
                out.append(Constraint(f"{name} {i + 1} >= {lo:g} {unit}", x, lo, unit, ok, True))
            elif abs(x / hi - 1) < tol:
                out.append(Constraint(f"{name} {i + 1} <= {hi:g} {unit}", x, hi, unit, ok, True))
            elif not ok:
                out.append(Constraint(f"{name} {i + 1} in bounds", x, hi, unit, False, False))
    L = chain.total_length
    out.append(
        Constraint("total length", L, spec.total_length, "m", L <= spec.total_length * (1 + eps),
                   L >= spec.total_length * (1 - tol))
    )  # fmt: skip
    if spec.total_mass is not None:
        M = chain.total_mass
        out.append(
            Constraint("total mass (payload included)", M, spec.total_mass, "kg",
                       M <= spec.total_mass * (1 + eps), M >= spec.total_mass * (1 - tol))
        )  # fmt: skip
    lo, hi = spec.guard_rad_s  # the band widened by the margin
    glo, ghi = spec.guard_band
    w = modes_rad_s(chain.masses, chain.lengths, chain.payload, chain.g)
    below, above = w[w < lo], w[w > hi]
    inside = int(np.sum((w >= lo) & (w <= hi)))
    band = "the band" + (f" widened by {100 * spec.margin:g} %" if spec.margin else "")
    out.append(Constraint(f"modes inside {band}", float(inside), 0.0, "", inside == 0, False))
    if below.size:
        x = float(spec.to_unit(below[-1]))
        out.append(
            Constraint(f"mode below {band}", x, glo, spec.unit, True,
                       below[-1] >= lo * (1 - tol))
        )  # fmt: skip
    if above.size:
        x = float(spec.to_unit(above[0]))
        out.append(
            Constraint(f"mode above {band}", x, ghi, spec.unit, True,
                       above[0] <= hi * (1 + tol))
        )  # fmt: skip
    if spec.catalogue is not None:
        cat = np.asarray(spec.catalogue)
        ok = bool(np.all(np.min(np.abs(chain.masses[:, None] / cat[None] - 1), axis=1) < 1e-12))
        out.append(Constraint("masses from the catalogue", float(ok), 1.0, "", ok, True))
    if spec.length_catalogue is not None:
        cat = np.asarray(spec.length_catalogue)
        ok = bool(np.all(np.min(np.abs(chain.lengths[:, None] / cat[None] - 1), axis=1) < 1e-12))
        out.append(Constraint("lengths from the catalogue", float(ok), 1.0, "", ok, True))
    return tuple(out)


def frequency_margin(spec: DesignSpec, chain: Chain) -> float:
    """The relative frequency margin ``m`` of ``chain``: its nearest natural frequencies
    below and above the band lie at ``low / (1 + m)`` and ``high * (1 + m)`` or beyond
    (``inf`` with no mode on either side; negative when a mode is inside the band)."""
    lo, hi = spec.band_rad_s
    w = modes_rad_s(chain.masses, chain.lengths, chain.payload, chain.g)
    c = np.sqrt(lo * hi)
    below, above = w[w < c], w[w >= c]
    r_lo = lo / below[-1] if below.size else np.inf
    r_hi = above[0] / hi if above.size else np.inf
    return float(min(r_lo, r_hi) - 1.0)
