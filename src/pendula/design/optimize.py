"""``design(spec)``: the chain that minimises the worst response over a band, under the
spec's constraints.

1. A coarse grid of periodic chains (two-valued cells: one mass and length, then another,
   repeated) at several numbers of links, each scaled into the bounds, evaluated at once
   (batched O(n) solves) on the optimiser's grid, and its modes checked: the chains with
   no mode in the band ("a gap over the band") rank first, by their worst level.
2. From the best of them, SLSQP in log-parameters on the epigraph form (minimise ``t``,
   ``t >= L(w_f)`` on the grid), with the exact adjoint gradients
   (:mod:`pendula.design.gradients`), the total length and mass, and the gap edges (the
   highest mode below the band and the lowest above stay outside it, widened by the spec's
   ``margin``).
3. Every candidate (the optimised chains and the seeds) is re-evaluated by the exact FRF of
   :mod:`pendula.frequency` on a fine grid with the maximum refined, and checked against
   every constraint; the best is the design. A graded design is therefore never worse than
   the best periodic chain of the grid.

If no chain of the grid or of the optimisation has a mode-free interval over the band,
:class:`DesignInfeasible` says so with the nearest achievable band.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize

from ..core.errors import ParameterError, PendulaError
from ..model.chain import Chain
from .problem import Problem
from .result import Comparison, Design
from .robust import Robustness, robust_phase
from .seeds import coverage, free_interval, n_values, periodic_grid, project, snap
from .spec import DesignSpec
from .verify import constraint_report, frequency_margin, verify_worst

__all__ = ["design", "DesignInfeasible", "verify_worst", "constraint_report"]

Arr = NDArray[Any]
ProgressFn = Callable[[int, int], None]


class DesignInfeasible(PendulaError):
    """No chain within the spec's bounds has a gap (no natural frequency) over the band.

    ``nearest`` is the nearest mode-free band found (in the spec's unit) and ``chain`` a
    chain that has it."""

    def __init__(self, message: str, nearest: tuple[float, float], chain: Chain) -> None:
        super().__init__(message)
        self.nearest = nearest
        self.chain = chain


# ---------------------------------------------------------------------- one start
def _run(
    prob: Problem, z0: Arr, history: list[tuple[int, int, float, float]], start: int,
    analytic: bool = True, maxiter: int = 150, fixed_masses: bool = False,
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
                  analytic, maxiter, 1e-7, fixed_masses)  # fmt: skip


def _run_margin(
    prob: Problem, z0: Arr, history: list[tuple[int, int, float, float]], start: int,
    k_below: int, maxiter: int, fixed_masses: bool,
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
                  fixed_masses)  # fmt: skip


def _slsqp(
    prob: Problem, x0: Arr, bounds: list[tuple[float, float]], cons: list[dict[str, Any]],
    watched: list[dict[str, Any]], history: list[tuple[int, int, float, float]], start: int,
    sign: float, analytic: bool, maxiter: int, ftol: float, fixed_masses: bool,
) -> Arr:  # fmt: skip
    """SLSQP on ``sign * x[-1]`` (the epigraph level or the negated margin), recording the
    level on the grid and the worst violation of the ``watched`` constraints per
    iteration; the masses held at ``x0`` with ``fixed_masses``. Returns ``z``."""
    if fixed_masses:
        p = prob.nfree
        bounds = [(x0[i], x0[i]) for i in range(p)] + bounds[p:]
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


# ---------------------------------------------------------------------- design
def design(
    spec: DesignSpec, seed: int = 0, progress: ProgressFn | None = None,
    starts: int = 4, analytic: bool = True, robust: Robustness | None = None,
    initial: Sequence[Chain] = (),
) -> Design:  # fmt: skip
    """The chain that minimises the worst-case level of ``spec``'s output over its band.

    Parameters
    ----------
    spec : DesignSpec
    seed : int
        Seeds the small random perturbations of the extra starts (reproducible).
    progress : callable(done, total), optional
    starts : int
        Optimisation starts (from the best chains of the coarse periodic grid).
    analytic : bool
        Exact adjoint gradients (default); ``False`` lets SLSQP difference the constraints
        (the baseline of ``benchmarks/bench_design.py``).
    initial : sequence of Chain, optional
        Chains of the spec's form to start from as well (each is also a candidate, so the
        design is never worse than one that meets the spec; e.g. the design at a smaller
        budget). Those outside the spec's bounds are ignored.
    robust : Robustness, optional
        Default: the spec's ``robust``. Minimise the ``robust.percentile`` of the worst
        level over a fixed set of perturbed chains (:mod:`pendula.design.robust`) instead
        of the nominal worst level; the nominal design is one of the candidates, so the
        result's percentile is never worse than the nominal design's on the same samples.

    Raises
    ------
    DesignInfeasible
        When no chain found within the bounds has a mode-free interval over the band; the
        message gives the nearest achievable band.

    Examples
    --------
    >>> s = DesignSpec(band=(3, 8), payload=20, links=(3, 3), mass_bounds=(0.5, 8),
    ...                length_bounds=(0.1, 1.0), total_length=1.5, total_mass=40)
    >>> d = design(s)
    >>> bool(d.worst_db < d.single.worst_db)
    True
    """
    if not isinstance(spec, DesignSpec):
        raise PendulaError("design() needs a DesignSpec")
    if robust is None:
        robust = spec.robust
    elif spec.objective == "margin":
        raise ParameterError("objective", "'worst' for a robust design", spec.objective)
    rng = np.random.default_rng(seed)
    cell = spec.cell if spec.form == "periodic" else 2
    nvals = n_values(spec)
    total = len(nvals) + starts + 2
    done = 0

    def tick() -> None:
        nonlocal done
        done += 1
        if progress:
            progress(min(done, total), total)

    seeds: list[tuple[float, int, Arr, Arr]] = []
    nearest: tuple[float, float, float, Arr, Arr] | None = None
    for n in nvals:
        M, L = periodic_grid(spec, n, min(cell, n))
        if M.shape[0]:
            prob = Problem(spec, n, None)
            worst = np.max(prob.batch_levels(M, L), axis=1)
            for i in np.argsort(worst)[:40]:
                a, b = free_interval(spec, M[i], L[i])
                cov = coverage(spec, a, b)
                gap_ok = cov >= 1.0 - 1e-12
                seeds.append((float(worst[i]) if gap_ok else np.inf, n, M[i], L[i]))
                score = cov + 1e-3 * np.log(min(b, 1e300) / max(a, 1e-300))
                if nearest is None or score > nearest[0]:
                    nearest = (score, a, b, M[i], L[i])
        tick()
    seeds.sort(key=lambda s: s[0])
    feasible_seeds = [s for s in seeds if np.isfinite(s[0])]
    # ---- starts: the best seeds, at most two per number of links
    chosen: list[tuple[float, int, Arr, Arr]] = []
    per_n: dict[int, int] = {}
    cap = max(2, -(-starts // len(nvals)))
    pool = feasible_seeds or seeds[: starts * 3]
    for s_ in pool:
        if per_n.get(s_[1], 0) < cap and len(chosen) < starts:
            chosen.append(s_)
            per_n[s_[1]] = per_n.get(s_[1], 0) + 1
    history: list[tuple[int, int, float, float]] = []
    candidates: list[tuple[Chain, str]] = [
        (Chain(s_[2], s_[3], payload=spec.payload, g=spec.g), "grid") for s_ in chosen
    ]
    runs = [(n, m0, l0, j >= 2) for j, (_, n, m0, l0) in enumerate(chosen)]
    for ch in initial:
        if spec.links[0] <= ch.n <= spec.links[1] and ch.payload == spec.payload:
            candidates.append((ch, "given"))
            runs.append((ch.n, ch.masses, ch.lengths, False))
    evaluations = 0
    for j, (n, m0, l0, perturb) in enumerate(runs):
        prob = Problem(spec, n, spec.cell if spec.form == "periodic" else None)
        z0 = prob.pack(m0, l0)
        if perturb:  # a perturbed start for diversity (reproducible by seed)
            z0 = z0 + rng.normal(0.0, 0.05, z0.size)
            lo_b = np.array([b[0] for b in prob.bounds()[:-1]])
            hi_b = np.array([b[1] for b in prob.bounds()[:-1]])
            z0 = np.clip(z0, lo_b, hi_b)
        z = _run(prob, z0, history, j, analytic=analytic)
        m, ell = project(spec, *prob.unpack(z))
        if spec.catalogue is not None:
            m = snap(spec, m)
            zf = prob.pack(m, ell)
            z = _run(prob, zf, history, j, analytic=analytic, fixed_masses=True)
            m2, ell = project(spec, *prob.unpack(z))
            m = snap(spec, m2)
        candidates.append((Chain(m, ell, payload=spec.payload, g=spec.g), "optimised"))
        if spec.objective == "margin":  # from the level-optimal chain, widen the margin
            zm = prob.pack(m, ell)
            zm = _run_margin(prob, zm, history, 50 + j, prob.gap_index(zm), 150,
                             spec.catalogue is not None)  # fmt: skip
            m, ell = project(spec, *prob.unpack(zm))
            if spec.catalogue is not None:
                m = snap(spec, m)
            candidates.append((Chain(m, ell, payload=spec.payload, g=spec.g), "optimised"))
        evaluations += prob.evaluations
        tick()
    # ---- verification: exact FRF on a fine grid, every constraint, no mode in the band
    scored: list[tuple[float, float, Chain, str]] = []
    for ch, kind in candidates:
        cons = constraint_report(spec, ch)
        if not all(c.holds for c in cons):
            continue
        worst, wf = verify_worst(spec, ch)
        scored.append((worst, wf, ch, kind))
    tick()
    if not scored:
        assert nearest is not None
        _, a, b, m, ell = nearest
        ch = Chain(m, ell, payload=spec.payload, g=spec.g)
        lo_u = float(spec.to_unit(a)) if a > 0 else 0.0
        hi_u = float(spec.to_unit(b)) if np.isfinite(b) else np.inf
        where = (
            f"{lo_u:.4g}-{hi_u:.4g} {spec.unit}" if np.isfinite(hi_u)
            else f"above {lo_u:.4g} {spec.unit} (above every mode)"
        )  # fmt: skip
        glo, ghi = spec.guard_band
        over = f"{glo:.4g}-{ghi:.4g} {spec.unit} (the band widened by {100 * spec.margin:g} %)"
        if not spec.margin:
            over = f"{spec.band[0]:g}-{spec.band[1]:g} {spec.unit}"
        raise DesignInfeasible(
            f"no chain within the bounds has a gap over {over}: the nearest achievable "
            f"band is {where} "
            f"({ch.n} links, masses {np.round(m, 3).tolist()} kg)",
            (lo_u, hi_u), ch,
        )  # fmt: skip
    scored.sort(key=lambda t: t[0])
    if spec.objective == "margin":
        req = spec.required_db
        assert req is not None
        meets = [t for t in scored if t[0] <= req]
        if not meets:
            w0, _, c0, _ = scored[0]
            raise DesignInfeasible(
                f"no chain within the bounds keeps the level over {spec.band[0]:g}-"
                f"{spec.band[1]:g} {spec.unit} under required_db = {req:g} dB: the best "
                f"reaches {w0:.2f} dB ({c0.n} links)",
                spec.band, c0,
            )  # fmt: skip
        meets.sort(key=lambda t: (-frequency_margin(spec, t[2]), t[0]))
        scored = meets
    worst, wf, best, kind = scored[0]
    pct: float | None = None
    pct_nominal: float | None = None
    if robust is not None:
        pct, pct_nominal, best, kind, evals = robust_phase(spec, robust, scored, history)
        evaluations += evals
        worst, wf = verify_worst(spec, best)
    best = best.with_(name=spec.name or "design")
    if worst >= 0.0:
        # mode-free is not isolated: a band below every mode moves the payload with the cart
        w1 = float(spec.to_unit(best.modes(k=1).omega[0]))
        raise DesignInfeasible(
            f"no chain within the bounds isolates {spec.band[0]:g}-{spec.band[1]:g} "
            f"{spec.unit}: the best reaches {worst:+.1f} dB there (the payload follows the "
            f"cart); isolation starts above the lowest mode, {w1:.4g} {spec.unit} for that "
            "chain",
            (w1, float("inf")), best,
        )  # fmt: skip
    # ---- comparisons
    per = [s_ for s_ in feasible_seeds]
    periodic = None
    if per:
        pw = [(verify_worst(spec, Chain(s_[2], s_[3], payload=spec.payload, g=spec.g))[0], s_)
              for s_ in per[:3]]  # fmt: skip
        pw.sort(key=lambda t: t[0])
        s_ = pw[0][1]
        pc = Chain(s_[2], s_[3], payload=spec.payload, g=spec.g, name="best periodic (grid)")
        periodic = _compare(spec, pc, "best periodic chain of the grid")
    uni = Chain.uniform(best.n, mass=float(best.masses.mean()), length=float(best.lengths.mean()),
                        payload=spec.payload, g=spec.g).with_(name="uniform")  # fmt: skip
    single = Chain([float(best.masses.sum())], [best.total_length], payload=spec.payload,
                   g=spec.g, name="single pendulum")  # fmt: skip
    tick()
    return Design(
        spec=spec,
        chain=best,
        worst_db=worst,
        worst_frequency=float(spec.to_unit(wf)),
        constraints=constraint_report(spec, best),
        history=tuple(history),
        margin=frequency_margin(spec, best),
        origin=kind,
        periodic=periodic,
        uniform=_compare(spec, uni, "uniform chain of the same length and mass"),
        single=_compare(spec, single, "single pendulum of the same length and mass"),
        evaluations=evaluations,
        starts=len(runs),
        robust=robust,
        percentile_db=pct,
        nominal_percentile_db=pct_nominal,
    )


def _compare(spec: DesignSpec, chain: Chain, label: str) -> Comparison:
    w, wf = verify_worst(spec, chain, points=801)
    return Comparison(label=label, chain=chain, worst_db=w, worst_frequency=float(spec.to_unit(wf)))
