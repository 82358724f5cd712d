"""The polish stage of a design: SLSQP from a start, in log-parameters on the epigraph
form (minimise ``t``, ``t >= L(w_f)`` on the spec's grid, with the spec's damping), with
the exact adjoint gradients (:mod:`pendula.design.gradients`), the total length and mass,
and the gap edges (the highest mode below the band and the lowest above stay outside it,
widened by the spec's ``margin``); a catalogue's masses (or lengths) held while the
other values move.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize

from ..model.chain import Chain
from .problem import Problem
from .seeds import on_catalogues, project
from .verify import frequency_margin

# History is a type alias of the stages, not documented API (autodoc cannot sign an alias)
__all__ = ["polish_start"]

Arr = NDArray[Any]
# (start, iteration, worst dB on the optimiser's grid, worst constraint violation)
History = list[tuple[int, int, float, float]]


# ---------------------------------------------------------------------- one start
def _run(
    prob: Problem, z0: Arr, history: list[tuple[int, int, float, float]], start: int,
    analytic: bool = True, maxiter: int = 150, hold: str = "",
    first: dict[str, Any] | None = None,
) -> Arr:  # fmt: skip
    k_below = prob.gap_index(z0)
    cons = prob.constraints(k_below, analytic=analytic)
    if first is not None:  # the robust design's levels over the tail of the samples
        cons[0] = first
        lev0 = np.atleast_1d(-first["fun"](np.append(z0, 0.0)))
    else:
        lev0, _ = prob.levels(z0, gradient=False)
    x0 = np.append(z0, lev0.max() + 0.1)
    # the epigraph's own constraint (t >= levels) holds at every iterate: not a violation
    return _slsqp(prob, x0, prob.bounds(), cons, cons[1:], history, start, 1.0,
                  analytic, maxiter, 1e-7, hold)  # fmt: skip


def _run_margin(
    prob: Problem, z0: Arr, history: list[tuple[int, int, float, float]], start: int,
    k_below: int, maxiter: int, hold: str,
) -> Arr:  # fmt: skip
    """Maximise ``u = log(1 + m)`` with the levels at most ``required_db``."""
    spec = prob.spec
    assert spec.required_db is not None
    cons = prob.margin_constraints(k_below, spec.required_db)
    m, ell = prob.unpack(z0)
    m0 = frequency_margin(spec, Chain(m, ell, payload=spec.payload, g=spec.g))
    u_lo, u_hi = np.log1p(spec.margin), np.log(2.0)
    x0 = np.append(z0, np.clip(np.log1p(max(m0, 0.0)), u_lo, u_hi))
    bounds = prob.bounds()[:-1] + [(u_lo, u_hi)]
    return _slsqp(prob, x0, bounds, cons, cons, history, start, -1.0, True, maxiter, 1e-9,
                  hold)  # fmt: skip


def _slsqp(
    prob: Problem, x0: Arr, bounds: list[tuple[float, float]], cons: list[dict[str, Any]],
    watched: list[dict[str, Any]], history: list[tuple[int, int, float, float]], start: int,
    sign: float, analytic: bool, maxiter: int, ftol: float, hold: str,
) -> Arr:  # fmt: skip
    """SLSQP on ``sign * x[-1]`` (the epigraph level or the negated margin), recording the
    level on the grid and the worst violation of the ``watched`` constraints per
    iteration; the masses (``hold="masses"``) or the lengths (``"lengths"``) held at
    ``x0``. Returns ``z``."""
    p = prob.nfree
    held = {"": range(0), "masses": range(p), "lengths": range(p, 2 * p)}[hold]
    bounds = [(x0[i], x0[i]) if i in held else b for i, b in enumerate(bounds)]
    it = [0]

    def callback(x: Arr) -> None:
        it[0] += 1
        lev, _ = prob.levels(x[:-1], gradient=False)
        viol = max(0.0, -min(float(np.min(np.atleast_1d(c["fun"](x)))) for c in watched))
        history.append((start, it[0], float(lev.max()), viol))

    unit = np.zeros(x0.size)
    unit[-1] = sign
    res = minimize(
        lambda x: sign * x[-1], x0, jac=(lambda x: unit) if analytic else None,
        method="SLSQP", bounds=bounds, constraints=cons, callback=callback,
        options={"maxiter": maxiter, "ftol": ftol},
    )  # fmt: skip
    return np.asarray(res.x[:-1])


def polish_start(
    prob: Problem, masses: Arr, lengths: Arr, history: History, start: int,
    analytic: bool = True, margin_objective: bool = False,
) -> list[Chain]:  # fmt: skip
    """SLSQP from one chain (its masses and lengths, of ``prob``'s form); with a catalogue
    (of masses or of lengths), the values snapped to it and the others polished again with
    them held; with both catalogues the start itself, snapped. Returns the polished chain
    and, with ``margin_objective``, the chain of the widest frequency margin at the spec's
    ``required_db`` polished from it."""
    spec = prob.spec
    cat_m, cat_l = spec.catalogue is not None, spec.length_catalogue is not None
    hold = "masses" if cat_m else "lengths" if cat_l else ""
    if cat_m and cat_l:  # nothing continuous is left to polish
        return [Chain(*on_catalogues(spec, masses, lengths), payload=spec.payload, g=spec.g)]
    z = _run(prob, prob.pack(masses, lengths), history, start, analytic=analytic)
    m, ell = on_catalogues(spec, *project(spec, *prob.unpack(z)))
    if hold:
        z = _run(prob, prob.pack(m, ell), history, start, analytic=analytic, hold=hold)
        m, ell = on_catalogues(spec, *project(spec, *prob.unpack(z)))
    out = [Chain(m, ell, payload=spec.payload, g=spec.g)]
    if margin_objective:  # from the level-optimal chain, widen the margin
        zm = prob.pack(m, ell)
        zm = _run_margin(prob, zm, history, 50 + start, prob.gap_index(zm), 150, hold)
        m, ell = on_catalogues(spec, *project(spec, *prob.unpack(zm)))
        out.append(Chain(m, ell, payload=spec.payload, g=spec.g))
    return out
