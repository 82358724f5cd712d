"""``design(spec)``: the chain that minimises the worst response over a band, under the
spec's constraints, as a pipeline of named stages (:mod:`pendula.design.stages`):

1. **screen** -- a coarse grid of two-valued periodic chains at a few numbers of links
   (the comparison "best periodic chain", and the nearest achievable band if nothing
   isolates);
2. **global search** (default) -- per number of links, adaptive differential evolution
   over every chain within the bounds and totals, scored in batches by compiled O(n)
   kernels with the exact undamped worst level at the band's edges
   (:mod:`pendula.design.search`); ``search="local"`` starts from the grid's best instead;
3. **polish** -- SLSQP from the best distinct candidates, in log-parameters on the
   epigraph form with the exact adjoint gradients and the spec's damping
   (:mod:`pendula.design.polish`);
4. **verify** -- every candidate (polished or not) by the exact FRF of
   :mod:`pendula.frequency` on a fine grid with the maximum refined, and every
   constraint; the best is the design;
5. **compare** -- the single pendulum, the uniform chain and the best periodic chain of
   the same length and mass. A design that does not beat the single pendulum says so
   (:attr:`Design.beats_single`, the first line of its summary).

If no chain searched has a mode-free interval over the band, :class:`DesignInfeasible`
says so with the nearest achievable band.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core import validate as v
from ..core.errors import ParameterError, PendulaError
from ..model.chain import Chain
from .result import Design, SearchEffort
from .robust import Robustness, robust_phase
from .spec import DesignSpec
from .verify import constraint_report, frequency_margin, verify_worst

__all__ = ["design", "DesignInfeasible", "verify_worst", "constraint_report"]

Arr = NDArray[Any]
ProgressFn = Callable[[int, int], None]
#: The search methods of :func:`design`.
SEARCHES = ("global", "local")


class DesignInfeasible(PendulaError):
    """No chain within the spec's bounds has a gap (no natural frequency) over the band.

    ``nearest`` is the nearest mode-free band found (in the spec's unit) and ``chain`` a
    chain that has it."""

    def __init__(self, message: str, nearest: tuple[float, float], chain: Chain) -> None:
        super().__init__(message)
        self.nearest = nearest
        self.chain = chain


# ---------------------------------------------------------------------- design
def design(
    spec: DesignSpec, seed: int = 0, progress: ProgressFn | None = None,
    starts: int = 4, analytic: bool = True, robust: Robustness | None = None,
    initial: Sequence[Chain] = (), search: str = "global", budget: float | None = None,
    evaluations: int | None = None,
) -> Design:  # fmt: skip
    """The chain that minimises the worst-case level of ``spec``'s output over its band.

    Parameters
    ----------
    spec : DesignSpec
    seed : int
        Seeds the global search (and the perturbed starts of the local one): the same seed
        gives the same design, unless ``budget`` (wall time) stops the search.
    progress : callable(done, total), optional
        Called after each stage step (a number of links searched, a start polished).
    starts : int
        SLSQP starts: the best distinct candidates of the global search (at most two per
        number of links), or of the coarse periodic grid with ``search="local"``.
    analytic : bool
        Exact adjoint gradients (default); ``False`` lets SLSQP difference the constraints.
    robust : Robustness, optional
        Default: the spec's ``robust``. Minimise the ``robust.percentile`` of the worst
        level over a fixed set of perturbed chains (:mod:`pendula.design.robust`) instead
        of the nominal worst level; the nominal design is one of the candidates, so the
        result's percentile is never worse than the nominal design's on the same samples.
    initial : sequence of Chain, optional
        Chains of the spec's form to start from as well (each is also a candidate, so the
        design is never worse than one that meets the spec; e.g. the design at a smaller
        budget). Those outside the spec's bounds are ignored.
    search : {"global", "local"}
        ``"global"`` (default): a population search per number of links
        (:func:`pendula.design.stages.global_search`) before the polish; ``"local"``: SLSQP
        from the best chains of the coarse grid only (fast, and often a poor local optimum).
    budget : float, optional
        Seconds for the global search (shared among the numbers of links): a longer search
        than the default, which is bounded by ``evaluations``.
    evaluations : int, optional
        Chains scored by the global search in all (default 1500 per free parameter per
        number of links).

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
    >>> bool(d.worst_db < d.single.worst_db), d.beats_single
    (True, True)
    """
    from . import stages
    from .search import feasible_counts
    from .seeds import n_values

    t_start = time.perf_counter()
    if not isinstance(spec, DesignSpec):
        raise PendulaError("design() needs a DesignSpec")
    if search not in SEARCHES:
        raise ParameterError("search", "'global' or 'local'", search)
    starts = v.positive_int("starts", starts)
    seed = v.seed("seed", seed)
    if budget is not None:
        budget = v.positive_scalar("budget", budget)
    if evaluations is not None:
        evaluations = v.positive_int("evaluations", evaluations)
    if robust is None:
        robust = spec.robust
    elif spec.objective == "margin":
        raise ParameterError("objective", "'worst' for a robust design", spec.objective)
    rng = np.random.default_rng(seed)
    nvals = n_values(spec)
    counts = feasible_counts(spec) if search == "global" else nvals
    tick = _Ticks(len(nvals) + starts + 2 + (len(counts) if search == "global" else 0), progress)

    # 1. screen, 2. global search (or the grid's starts): candidates and SLSQP starts
    grid = stages.screen(spec, tick)
    pops: list[Any] = []
    if search == "global":
        pops = stages.global_search(spec, rng, evaluations, budget, tick)
        found = stages.polish_starts(pops, starts)
        runs = [(n, m0, l0) for _, n, m0, l0 in found]
        candidates = [(Chain(m0, l0, payload=spec.payload, g=spec.g), "global")
                      for _, _, m0, l0 in found]  # fmt: skip
    else:
        runs, candidates = _local_starts(spec, grid, nvals, starts, rng), []
    # the grid's best periodic chains are candidates too: never worse than the grid
    candidates += [(Chain(m0, l0, payload=spec.payload, g=spec.g), "grid")
                   for _, _, m0, l0 in grid.feasible[:2]]  # fmt: skip
    for ch in initial:
        if spec.links[0] <= ch.n <= spec.links[1] and ch.payload == spec.payload:
            candidates.append((ch, "given"))
            runs.append((ch.n, ch.masses, ch.lengths))
    # 3. polish, 4. verify (and round to the resolution)
    history: list[tuple[int, int, float, float]] = []
    polished, evaluations_slsqp = stages.polish(spec, runs, history, analytic, tick)
    scored = stages.verify(spec, candidates + polished)
    tick()
    screened = sum(p.evaluations for p in pops)
    if not scored:
        how = (
            f"the global search scored {screened} chains of {counts[0]}-{counts[-1]} links and "
            "the polish found none with the band free of modes" if search == "global" and counts
            else "the grid and its local optimisation found none with the band free of modes"
        )  # fmt: skip
        _raise_infeasible(spec, stages.nearest_band(spec, grid, pops), how)
    if spec.objective == "margin":
        scored = _meeting_required(spec, scored)
    unrounded: float | None = None
    if spec.resolution is not None and robust is None:
        unrounded = scored[0][0]
        scored = _rounded(spec, scored, "no design")
    worst, wf, best, kind = scored[0]
    pct: float | None = None
    pct_nominal: float | None = None
    if robust is not None:
        # five starts: the global search leaves several near-equal nominal optima, and the
        # most robust is often not among the best two (gantry: -51.75 dB with two, -55.00)
        pct, pct_nominal, best, kind, evals = robust_phase(spec, robust, scored, history, 5)
        evaluations_slsqp += evals
        worst, wf = verify_worst(spec, best)
        if spec.resolution is not None:
            unrounded = worst
            worst, wf, best, kind = _rounded(spec, [(worst, wf, best, kind)],
                                             "the robust design")[0]  # fmt: skip
    best = best.with_(name=spec.name or "design")
    _check_isolates(spec, worst, best)
    # 5. compare with the trivial answers
    periodic, uniform, single = stages.compare(spec, best, grid, scored)
    tick()
    effort = SearchEffort(
        method=search, link_counts=tuple(counts), evaluations=screened,
        polished=len(runs), best=stages.distinct_best(scored),
        seconds=time.perf_counter() - t_start,
    )  # fmt: skip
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
        uniform=uniform,
        single=single,
        evaluations=evaluations_slsqp,
        starts=len(runs),
        robust=robust,
        percentile_db=pct,
        nominal_percentile_db=pct_nominal,
        search=effort,
        unrounded_db=unrounded,
    )


Scored = list[tuple[float, float, Chain, str]]


class _Ticks:
    """The progress callback, called with (done, total) after each stage step."""

    def __init__(self, total: int, progress: ProgressFn | None) -> None:
        self.total, self.done, self.progress = total, 0, progress

    def __call__(self) -> None:
        self.done += 1
        if self.progress:
            self.progress(min(self.done, self.total), self.total)


def _local_starts(
    spec: DesignSpec, grid: Any, nvals: Sequence[int], starts: int, rng: np.random.Generator
) -> list[tuple[int, Arr, Arr]]:
    """``search="local"``: the grid's best chains (a few per number of links), the third
    and later moved a little for diversity (reproducible by seed)."""
    chosen: list[tuple[float, int, Arr, Arr]] = []
    per_n: dict[int, int] = {}
    cap = max(2, -(-starts // len(nvals)))
    for s_ in grid.feasible or grid.seeds[: starts * 3]:
        if per_n.get(s_[1], 0) < cap and len(chosen) < starts:
            chosen.append(s_)
            per_n[s_[1]] = per_n.get(s_[1], 0) + 1
    runs = []
    for j, (_, n, m0, l0) in enumerate(chosen):
        if j >= 2:
            m0, l0 = _perturbed(spec, n, m0, l0, rng)
        runs.append((n, m0, l0))
    return runs


def _by_margin(spec: DesignSpec, scored: Scored) -> Scored:
    """``objective="margin"``: the chains keeping the level under ``required_db``, the
    widest frequency margin first (then the lowest level)."""
    req = float(spec.required_db if spec.required_db is not None else 0.0)
    meets = [t for t in scored if t[0] <= req]
    meets.sort(key=lambda t: (-frequency_margin(spec, t[2]), t[0]))
    return meets


def _meeting_required(spec: DesignSpec, scored: Scored) -> Scored:
    meets = _by_margin(spec, scored)
    if not meets:
        w0, _, c0, _ = scored[0]
        raise DesignInfeasible(
            f"no chain within the bounds keeps the level over {spec.band[0]:g}-"
            f"{spec.band[1]:g} {spec.unit_label} under required_db = {spec.required_db:g} dB: "
            f"the best reaches {w0:.2f} dB ({c0.n} links)",
            spec.band, c0,
        )  # fmt: skip
    return meets


def _rounded(spec: DesignSpec, scored: Scored, what: str) -> Scored:
    """Stage 4b: the candidates rounded to the spec's resolution and verified again,
    ranked as the objective ranks them; DesignInfeasible if none still meets the spec."""
    from . import stages

    rs = stages.rounded(spec, scored)
    if spec.objective == "margin":
        rs = _by_margin(spec, rs)
    if not rs:
        raise DesignInfeasible(
            f"{what} rounded to the resolution {spec.resolution} (kg, m) still meets the spec "
            "(its bounds, totals and mode-free band)", spec.band, scored[0][2],
        )  # fmt: skip
    return rs


def _check_isolates(spec: DesignSpec, worst: float, best: Chain) -> None:
    """Mode-free is not isolated: a band below every mode moves the payload with the cart,
    and a chain can amplify a band above its modes; DesignInfeasible then."""
    if worst < 0.0:
        return
    w1 = float(spec.to_unit(best.modes(k=1).omega[0]))
    if spec.band[0] < w1:
        why = f"isolation starts above the lowest mode, {w1:.4g} {spec.unit_label} for that chain"
        nearest = (w1, float("inf"))
    else:  # the band is above the lowest mode and still not attenuated
        why = (f"every chain found amplifies it (its lowest mode is at {w1:.4g} "
               f"{spec.unit_label}, below the band)")  # fmt: skip
        nearest = (float(spec.band[0]), float(spec.band[1]))
    follows = "the payload follows the cart" if worst < 1.0 else "the payload amplifies the cart"
    raise DesignInfeasible(
        f"no chain within the bounds isolates {spec.band[0]:g}-{spec.band[1]:g} "
        f"{spec.unit_label}: the best reaches {worst:+.1f} dB there ({follows}); {why}",
        nearest, best,
    )  # fmt: skip


def _perturbed(
    spec: DesignSpec, n: int, m0: Arr, l0: Arr, rng: np.random.Generator
) -> tuple[Arr, Arr]:
    """A start near ``(m0, l0)``: log-parameters moved by 5 % (sigma), within the bounds."""
    from .problem import Problem

    prob = Problem(spec, n, spec.cell if spec.form == "periodic" else None)
    z0 = prob.pack(m0, l0)
    z0 = z0 + rng.normal(0.0, 0.05, z0.size)
    lo_b = np.array([b[0] for b in prob.bounds()[:-1]])
    hi_b = np.array([b[1] for b in prob.bounds()[:-1]])
    return prob.unpack(np.clip(z0, lo_b, hi_b))


def _raise_infeasible(spec: DesignSpec, nearest: Any, how: str) -> None:
    assert nearest is not None
    _, a, b, m, ell = nearest
    ch = Chain(m, ell, payload=spec.payload, g=spec.g)
    lo_u = float(spec.to_unit(a)) if a > 0 else 0.0
    hi_u = float(spec.to_unit(b)) if np.isfinite(b) else np.inf
    where = (
        f"{lo_u:.4g}-{hi_u:.4g} {spec.unit_label}" if np.isfinite(hi_u)
        else f"above {lo_u:.4g} {spec.unit_label} (above every mode)"
    )  # fmt: skip
    glo, ghi = spec.guard_band
    over = f"{glo:.4g}-{ghi:.4g} {spec.unit_label} (the band widened by {100 * spec.margin:g} %)"
    if not spec.margin:
        over = f"{spec.band[0]:g}-{spec.band[1]:g} {spec.unit_label}"
    raise DesignInfeasible(
        f"no chain within the bounds has a gap over {over}: the nearest achievable "
        f"band is {where} "
        f"({ch.n} links, masses {np.round(m, 3).tolist()} kg); {how}",
        (lo_u, hi_u), ch,
    )  # fmt: skip
