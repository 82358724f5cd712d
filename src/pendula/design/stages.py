"""The stages of :func:`pendula.design.optimize.design`, each callable on its own:

1. :func:`screen` -- a coarse grid of two-valued periodic chains per number of links,
   batched on the spec's grid: the comparison "best periodic chain", the starts of the
   local search, and the nearest achievable band when nothing isolates.
2. :func:`global_search` -- per number of links, a population search over the chains that
   meet the constraints, scored by compiled O(n) kernels (:mod:`pendula.design.search`).
3. :func:`polish` -- SLSQP with exact adjoint gradients and the spec's damping from each
   start (:mod:`pendula.design.polish`).
4. :func:`verify` -- every candidate by the exact FRF of :mod:`pendula.frequency` on a fine
   grid (not the optimiser's) and every constraint; the ranked survivors.
5. :func:`compare` -- the trivial answers of the same length and mass: the single
   pendulum, the uniform chain, the best periodic chain of the grid.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..model.chain import Chain
from .polish import History, polish_start
from .problem import Problem
from .result import Comparison
from .search import Population, evolve, feasible_counts, genotype
from .seeds import coverage, free_interval, n_values, periodic_grid
from .spec import DesignSpec
from .verify import constraint_report, modes_in_band, verify_worst

__all__ = [
    "Screen", "screen", "nearness", "nearest_band", "global_search", "polish_starts",
    "polish", "verify", "compare", "distinct_best", "round_chain", "rounded", "inherited",
    "EVALUATIONS_PER_DIM",
]  # fmt: skip

Arr = NDArray[Any]
Tick = Callable[[], None]
#: Default chains scored per number of links, per free parameter.
EVALUATIONS_PER_DIM = 1500


@dataclass
class Screen:
    """The coarse periodic grid: ``seeds`` (grid worst dB or inf without a gap over the
    band, n, masses, lengths), best first; ``nearest`` (score, edge below, edge above,
    masses, lengths) of the chain with the widest mode-free interval over the band."""

    seeds: list[tuple[float, int, Arr, Arr]]
    nearest: tuple[float, float, float, Arr, Arr] | None

    @property
    def feasible(self) -> list[tuple[float, int, Arr, Arr]]:
        return [s for s in self.seeds if np.isfinite(s[0])]


def screen(spec: DesignSpec, tick: Tick | None = None) -> Screen:
    """Stage 1: the coarse grid of two-valued periodic chains (a few numbers of links)."""
    cell = spec.cell if spec.form == "periodic" else 2
    seeds: list[tuple[float, int, Arr, Arr]] = []
    nearest: tuple[float, float, float, Arr, Arr] | None = None
    for n in n_values(spec):
        M, L = periodic_grid(spec, n, min(cell, n))
        if M.shape[0]:
            prob = Problem(spec, n, None)
            worst = np.max(prob.batch_levels(M, L), axis=1)
            for i in np.argsort(worst)[:40]:
                a, b = free_interval(spec, M[i], L[i])
                gap_ok = coverage(spec, a, b) >= 1.0 - 1e-12
                seeds.append((float(worst[i]) if gap_ok else np.inf, n, M[i], L[i]))
                score = nearness(spec, a, b)
                if nearest is None or score > nearest[0]:
                    nearest = (score, a, b, M[i], L[i])
        if tick:
            tick()
    seeds.sort(key=lambda s: s[0])
    return Screen(seeds, nearest)


def nearness(spec: DesignSpec, a: float, b: float) -> float:
    """How near the mode-free interval ``(a, b)`` (rad/s) comes to covering the guarded
    band: the covered fraction (log frequency), ties broken by the interval's width."""
    return coverage(spec, a, b) + 1e-3 * float(np.log(min(b, 1e300) / max(a, 1e-300)))


def nearest_band(
    spec: DesignSpec, grid: Screen, pops: Sequence[Population] = (), k: int = 12
) -> tuple[float, float, float, Arr, Arr] | None:
    """The chain whose mode-free interval comes nearest to covering the band (score, edge
    below, edge above in rad/s, masses, lengths): the grid's nearest, or one of the best
    ``k`` members of each population of the global search (with the fewest modes inside
    the band, and so often far nearer than any two-valued periodic chain)."""
    best = grid.nearest
    for pop in pops:
        top = min(k, pop.U.shape[0])
        if not top:
            continue
        M, L = pop.geno.chains(pop.U[:top])
        for m, ell in zip(M, L, strict=True):
            a, b = free_interval(spec, m, ell)
            score = nearness(spec, a, b)
            if best is None or score > best[0]:
                best = (score, a, b, m, ell)
    return best


def global_search(
    spec: DesignSpec, rng: np.random.Generator, evaluations: int | None = None,
    seconds: float | None = None, tick: Tick | None = None,
) -> list[Population]:  # fmt: skip
    """Stage 2: a population search per number of links that the totals allow.

    ``evaluations`` is the total of chains scored (default :data:`EVALUATIONS_PER_DIM`
    per free parameter per number of links), shared among the link counts in proportion
    to their free parameters; ``seconds`` (optional) a wall-time budget shared the same
    way, which then also lifts the default evaluations (a longer search)."""
    counts = feasible_counts(spec)
    genos = [genotype(spec, n) for n in counts]
    dims = np.array([g.dim for g in genos], dtype=float)
    if evaluations is None:
        per = EVALUATIONS_PER_DIM * dims * (1 if seconds is None else 1000)
    else:
        per = evaluations * dims / dims.sum()
    t0 = time.perf_counter()
    out: list[Population] = []
    left = float(dims.sum())
    for g, e in zip(genos, per, strict=True):
        deadline = None
        if seconds is not None:
            now = time.perf_counter() - t0
            deadline = time.perf_counter() + max(0.0, seconds - now) * g.dim / left
        left -= g.dim
        parents = inherited(out[-1], g) if out and out[-1].geno.n == g.n - 1 else None
        out.append(evolve(g, rng, int(max(e, 2)), deadline=deadline, initial=parents))
        if tick:
            tick()
    return out


def inherited(prev: Population, geno: Any, k: int = 3) -> Arr | None:
    """Starting members at ``geno.n`` links from the best ``k`` distinct members of ``prev``
    (``n - 1`` links): a graded chain with one more link, the lightest and shortest the
    bounds allow, at every position (it adds a mode far above the parents' and hardly
    changes the rest), so that a population at ``n`` links starts about as good as the
    best at ``n - 1``; a periodic cell as it is."""
    idx = prev.distinct(k)
    if not idx:
        return None
    P = prev.U[idx]
    if geno.p == prev.geno.p:  # periodic: the same cell
        return np.asarray(P)
    p0 = prev.geno.p
    rows = []
    for u in P:
        for j in range(p0 + 1):
            um = np.insert(u[:p0], j, 0.0)
            ul = np.insert(u[p0 : 2 * p0], j, 0.0)
            rows.append(np.concatenate((um, ul, u[2 * p0 :])))
    return np.asarray(rows)


def polish_starts(
    pops: Sequence[Population], count: int, per_n: int = 2
) -> list[tuple[float, int, Arr, Arr]]:
    """The best ``count`` distinct feasible members over all populations (at most
    ``per_n`` per number of links): (score, n, masses, lengths), best first."""
    pool = []
    for pop in pops:
        idx = pop.distinct(per_n)
        if idx:
            M, L = pop.geno.chains(pop.U[idx])
            pool += [(float(pop.scores[i]), pop.geno.n, M[j], L[j]) for j, i in enumerate(idx)]
    pool.sort(key=lambda t: t[0])
    return pool[:count]


def polish(
    spec: DesignSpec, starts: Sequence[tuple[int, Arr, Arr]], history: History,
    analytic: bool = True, tick: Tick | None = None,
) -> tuple[list[tuple[Chain, str]], int]:  # fmt: skip
    """Stage 3: SLSQP from each ``(n, masses, lengths)``; the polished chains (``"optimised"``)
    and the level-and-gradient evaluations spent."""
    out: list[tuple[Chain, str]] = []
    evals = 0
    for j, (n, m0, l0) in enumerate(starts):
        prob = Problem(spec, n, spec.cell if spec.form == "periodic" else None)
        for ch in polish_start(prob, m0, l0, history, j, analytic=analytic,
                               margin_objective=spec.objective == "margin"):  # fmt: skip
            out.append((ch, "optimised"))
        evals += prob.evaluations
        if tick:
            tick()
    return out, evals


def verify(
    spec: DesignSpec, candidates: Sequence[tuple[Chain, str]]
) -> list[tuple[float, float, Chain, str]]:
    """Stage 4: the candidates that meet every constraint, with their worst level (dB) and
    where (rad/s) by the exact FRF on a fine grid, best first (stable among equals)."""
    scored = []
    for ch, kind in candidates:
        if not all(c.holds for c in constraint_report(spec, ch)):
            continue
        worst, wf = verify_worst(spec, ch)
        scored.append((worst, wf, ch, kind))
    scored.sort(key=lambda t: t[0])
    return scored


def _steps(x: Arr, step: float, lo: float, hi: float, budget: float | None) -> Arr | None:
    """``x`` rounded to multiples of ``step`` inside ``[lo, hi]``; while the sum is over
    ``budget``, the largest value that can steps down. None if it cannot get under."""
    k = np.clip(np.round(x / step), np.ceil(lo / step - 1e-9), np.floor(hi / step + 1e-9))
    kmin = np.ceil(lo / step - 1e-9)
    if budget is not None:
        for _ in range(10 * x.size + 1000):
            if k.sum() * step <= budget * (1 + 1e-12):
                break
            free = np.flatnonzero(k > kmin)
            if not free.size:
                return None
            k[free[np.argmax(k[free])]] -= 1
        else:
            return None
    return np.asarray(k * step)


def round_chain(spec: DesignSpec, chain: Chain) -> Chain | None:
    """Stage 4b: ``chain`` rounded to the spec's ``resolution`` (masses and lengths, unless
    from a catalogue), inside the bounds and totals; None if that cannot be done."""
    assert spec.resolution is not None
    dm, dl = spec.resolution
    m = chain.masses
    if spec.catalogue is None:
        budget = None if spec.total_mass is None else spec.total_mass - spec.payload
        mr = _steps(m, dm, *spec.mass_bounds, budget)
        if mr is None:
            return None
        m = mr
    ell = chain.lengths
    if spec.length_catalogue is None:
        lr = _steps(ell, dl, *spec.length_bounds, spec.total_length)
        if lr is None:
            return None
        ell = lr
    return Chain(m, ell, payload=spec.payload, g=spec.g)


def rounded(
    spec: DesignSpec, scored: Sequence[tuple[float, float, Chain, str]]
) -> list[tuple[float, float, Chain, str]]:
    """The verified candidates rounded to the spec's resolution and verified again (every
    constraint, the exact FRF on a fine grid), best first; those that no longer meet the
    spec (a mode moved into the band) are dropped."""
    out = []
    for _, _, ch, kind in scored[:6]:
        r = round_chain(spec, ch)
        if r is not None:
            out.append((r, kind))
    return verify(spec, out)


def _compare(spec: DesignSpec, chain: Chain, label: str) -> Comparison:
    w, wf = verify_worst(spec, chain, points=801)
    return Comparison(
        label=label, chain=chain, worst_db=w, worst_frequency=float(spec.to_unit(wf)),
        modes_in_band=modes_in_band(spec, chain),
    )  # fmt: skip


def compare(
    spec: DesignSpec, best: Chain, grid: Screen,
    scored: Sequence[tuple[float, float, Chain, str]] = (),
) -> tuple[Comparison | None, Comparison, Comparison]:  # fmt: skip
    """Stage 5: the best periodic chain of the grid (None without one), the uniform chain
    of ``best``'s total length and mass, and the single pendulum of the hook height
    (``spec.total_length``) hanging ``best``'s mass. The grid's chains already
    verified (``kind == "grid"`` in ``scored``) are not verified again."""
    periodic = None
    done = [(w, wf, ch) for w, wf, ch, kind in scored if kind == "grid"]
    if done:
        w, wf, ch = min(done, key=lambda t: t[0])
        periodic = Comparison(
            label="best periodic chain of the grid", chain=ch.with_(name="best periodic (grid)"),
            worst_db=w, worst_frequency=float(spec.to_unit(wf)),
            modes_in_band=modes_in_band(spec, ch),
        )  # fmt: skip
    elif grid.feasible:
        pw = [(verify_worst(spec, Chain(s_[2], s_[3], payload=spec.payload, g=spec.g))[0], s_)
              for s_ in grid.feasible[:2]]  # fmt: skip
        pw.sort(key=lambda t: t[0])
        s_ = pw[0][1]
        pc = Chain(s_[2], s_[3], payload=spec.payload, g=spec.g, name="best periodic (grid)")
        periodic = _compare(spec, pc, "best periodic chain of the grid")
    uni = Chain.uniform(best.n, mass=float(best.masses.mean()), length=float(best.lengths.mean()),
                        payload=spec.payload, g=spec.g).with_(name="uniform")  # fmt: skip
    # the trivial answer: one pendulum hanging the same mass from the hook height (its level
    # does not depend on the mass; a chain shorter than the hook height is compared with it)
    single = Chain([float(best.masses.sum())], [spec.total_length], payload=spec.payload,
                   g=spec.g, name="single pendulum")  # fmt: skip
    return (
        periodic,
        _compare(spec, uni, "uniform chain of the same length and mass"),
        _compare(spec, single, "single pendulum of the hook height and the same mass"),
    )


def distinct_best(
    scored: Sequence[tuple[float, float, Chain, str]], k: int = 4, tol_db: float = 0.01
) -> tuple[tuple[int, float], ...]:
    """The best ``k`` verified candidates that differ in links or by more than ``tol_db``:
    (links, worst dB)."""
    out: list[tuple[int, float]] = []
    for w, _, ch, _ in scored:
        if not any(n == ch.n and abs(w - w0) <= tol_db for n, w0 in out):
            out.append((ch.n, float(w)))
        if len(out) == k:
            break
    return tuple(out)
