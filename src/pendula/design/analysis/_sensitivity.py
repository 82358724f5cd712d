"""Sensitivities of a tolerance analysis from exact derivatives of the nominal chain
(internal; :meth:`pendula.design.tolerance.ToleranceAnalysis.sensitivity`).

* The worst level over the grid, ``max_f L(w_f)``: where the maximum is attained at one
  grid point ``f*``, its derivative is that of ``L(w_f*)`` (the envelope theorem), given by
  the adjoint of the O(n) solve (:func:`pendula.design.gradients.string_levels`).
* A gap edge, the natural frequency ``omega_k = sqrt(lambda_k)`` of the nominal mode number
  followed in the samples: ``d omega / dp = (d lambda / dp) / (2 omega)``, with the
  eigenvalue derivatives of the beaded string (:func:`pendula.design.problem.string_eigen`).

Slopes are per unit relative change of a part (``p dQ/dp``), like the regression's.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ...core.errors import ParameterError
from ...core.units import to_rad_s
from ..gradients import chain_damping_arrays, string_levels
from ..problem import string_eigen

if TYPE_CHECKING:  # pragma: no cover
    from .tolerance import ToleranceAnalysis

__all__ = ["gradient_slopes"]

Arr = NDArray[np.float64]


def gradient_slopes(res: ToleranceAnalysis, quantity: str, gap: int | None) -> tuple[Arr, Arr]:
    """``(mass slopes, length slopes)`` of ``quantity`` (``gap`` = 0-based gap for the
    ``"gapJ_lower"``/``"gapJ_upper"`` quantities, None for ``"worst_db"``)."""
    c: Any = res.chain
    if c is None:
        raise ParameterError("method", "'regression' (the analysis has no nominal chain)")
    if gap is None:
        if not np.isfinite(res.nominal_worst_db):
            raise ParameterError(
                "method",
                "'regression' (the nominal chain has a mode inside the band: its worst "
                "level is infinite and has no derivative)",
            )
        try:
            cj, cd, alpha, beta = chain_damping_arrays(res.damping, c.n)
        except ParameterError:
            raise ParameterError(
                "method", "'regression' (modal damping has no local adjoint)"
            ) from None
        w = to_rad_s(res.frequencies, res.unit, c.omega0)
        lev, gm, gl = string_levels(
            c.masses[None], c.lengths[None], c.payload, c.g, w, cj, cd, alpha, beta, -1
        )
        assert gm is not None and gl is not None
        i = int(np.argmax(lev[0]))
        return gm[0, i] * c.masses, gl[0, i] * c.lengths
    from ._gaps import nominal_gap_indices

    ia, ib, _, _ = nominal_gap_indices(c)[gap]
    index = ia if quantity.endswith("_lower") else ib
    lam, dm, dl = string_eigen(c.masses, c.lengths, c.payload, c.g, index)
    om = np.sqrt(lam)
    # the edge in the analysis' unit is proportional to omega
    scale = float(to_rad_s(np.array([1.0]), res.unit, c.omega0)[0])
    dq = 1.0 / (2.0 * om * scale)
    return dm * dq * c.masses, dl * dq * c.lengths
