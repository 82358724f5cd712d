"""Robust design: minimise a high percentile of the worst in-band level over a fixed set of
Monte Carlo perturbations of the parts (common random numbers).

The perturbations are the relative draws of :func:`pendula.design.analysis.tolerance.draw_samples`
(``m_i (1 + t_m xi)``, ``l_i (1 + t_l xi)``, the same generator and seed), so that
``tolerance_analysis(design.chain, mass_tol, length_tol, samples=samples, seed=seed)`` sees
exactly the chains the optimiser saw. The percentile itself is not smooth; each pass takes
the *tail* (the samples at or above the percentile at the current chain) and minimises the
worst level over the tail and the grid (an epigraph, with the batched adjoint gradients of
:func:`pendula.design.gradients.string_levels`: ``dX/dz`` of a perturbed chain is that of
its own parts, scaled by the same ratio). The candidates (every verified nominal candidate
and every robust pass) are ranked by the percentile on a fine grid.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..model.chain import Chain
from .gradients import string_levels
from .problem import Problem
from .robustness import Robustness
from .spec import DesignSpec

__all__ = ["Robustness", "percentile_db", "sample_worst", "robust_phase"]

Arr = NDArray[Any]
#: Frequencies of the fine log grid on which candidates are ranked.
RANK_POINTS = 1200


def _quantile(x: Arr, q: float) -> float:
    return float(np.quantile(x, q / 100.0, method="inverted_cdf"))


def sample_worst(spec: DesignSpec, r: Robustness, chain: Chain, points: int = RANK_POINTS) -> Arr:
    """The worst level (dB) over the band of each perturbed chain, on a fine log grid."""
    m, ell = r.perturb(chain.masses, chain.lengths)
    d = spec.damping_for(chain.n)
    lev, _, _ = string_levels(
        m, ell, spec.payload, spec.g, spec.grid(points), d.joint_coefficients(chain.n),
        d.drag_coefficients(chain.n), beta=float(d.beta), mass=spec.mass_index(chain.n),
        gradient=False,
    )  # fmt: skip
    return np.asarray(np.max(np.where(np.isnan(lev), np.inf, lev), axis=1))


def percentile_db(spec: DesignSpec, r: Robustness, chain: Chain) -> float:
    """The robust objective of ``chain``: the percentile of :func:`sample_worst`."""
    return _quantile(sample_worst(spec, r, chain), r.percentile)


def robust_constraint(prob: Problem, r: Robustness, tail: Arr) -> dict[str, Any]:
    """SLSQP constraint ``t >= L_s(w_f)`` for every sample ``s`` of ``tail`` and grid point."""
    s = prob.spec
    ones = np.ones(prob.n)
    xm_all, xl_all = r.perturb(ones, ones)
    xm, xl = xm_all[tail], xl_all[tail]

    def lev(x: Arr, gradient: bool) -> tuple[Arr, Arr | None]:
        m, ell = prob.unpack(x[:-1])
        M, L = m * xm, ell * xl
        prob.evaluations += 1
        out, gm, gl = string_levels(
            M, L, s.payload, s.g, prob.omegas, prob.joints, prob.drag, beta=prob.beta,
            mass=prob.q, gradient=gradient,
        )  # fmt: skip
        if not gradient:
            return out.reshape(-1), None
        assert gm is not None and gl is not None
        J = np.concatenate(((gm * M[:, None, :]) @ prob.P, (gl * L[:, None, :]) @ prob.P), axis=2)
        return out.reshape(-1), J.reshape(-1, J.shape[-1])

    def fun(x: Arr) -> Arr:
        return x[-1] - lev(x, False)[0]

    def jac(x: Arr) -> Arr:
        _, J = lev(x, True)
        assert J is not None
        return np.hstack((-J, np.ones((J.shape[0], 1))))

    return {"type": "ineq", "fun": fun, "jac": jac}


def robust_phase(
    spec: DesignSpec, r: Robustness, scored: list[tuple[float, float, Chain, str]],
    history: list[tuple[int, int, float, float]], starts: int = 2,
) -> tuple[float, float, Chain, str, int]:  # fmt: skip
    """The robust phase: from the best nominal candidates, passes over the samples' tail;
    every verified candidate ranked by the percentile. Returns (percentile of the chosen,
    percentile of the nominal design, chain, origin, evaluations)."""
    from .polish import _run
    from .seeds import on_catalogues
    from .seeds import project as _project
    from .verify import constraint_report

    ranked = [
        (percentile_db(spec, r, ch), i, ch, kind) for i, (_, _, ch, kind) in enumerate(scored)
    ]
    pct_nominal = ranked[0][0]
    evals = 0
    order = len(ranked)
    for j, (_, _, ch, _) in enumerate(scored[:starts]):
        prob = Problem(spec, ch.n, spec.cell if spec.form == "periodic" else None)
        z = prob.pack(ch.masses, ch.lengths)
        for _ in range(r.passes):
            m, ell = prob.unpack(z)
            sw = sample_worst(
                spec, r, Chain(m, ell, payload=spec.payload, g=spec.g), prob.omegas.size
            )
            tail = np.flatnonzero(sw >= _quantile(sw, r.percentile))
            z = _run(prob, z, history, 100 + j, first=robust_constraint(prob, r, tail))
            m, ell = on_catalogues(spec, *_project(spec, *prob.unpack(z)))
            cand = Chain(m, ell, payload=spec.payload, g=spec.g)
            if all(c.holds for c in constraint_report(spec, cand)):
                ranked.append((percentile_db(spec, r, cand), order, cand, "robust"))
                order += 1
            z = prob.pack(m, ell)
        evals += prob.evaluations
    ranked.sort(key=lambda t: (t[0], t[1]))
    best = ranked[0]
    return best[0], pct_nominal, best[2].with_(name=spec.name or "design"), best[3], evals
