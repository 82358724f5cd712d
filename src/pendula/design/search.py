"""The global stage of a design: per number of links, a population search over the chains
that meet the spec's constraints, scored in batches by compiled O(n) kernels.

Each number of links ``n`` is a search of its own (the discrete choices a local optimiser
cannot change: ``n`` and, inside it, the number of modes below the band, which the
population visits freely). A candidate is a point of the unit cube decoded into a chain
inside the bounds and totals (:mod:`pendula.design._search_kernels`), scored by the exact
undamped worst level over the band (two evaluations at the band's edges when the band is
mode-free) or as infeasible with a mode inside the band widened by the margin.

The population method is adaptive differential evolution (JADE: Zhang & Sanderson 2009,
"current-to-pbest/1" with binomial crossover and self-adapted ``F`` and ``CR``), in numpy,
one batch of kernel evaluations per generation, seeded by a Sobol screen of the cube. It
is reproducible from ``seed``; ``evaluations`` bounds the work per number of links and
``deadline`` (a ``time.perf_counter()`` value) stops it early.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.stats import qmc

from ._search_kernels import INFEASIBLE, decode, screen
from .spec import DesignSpec

__all__ = ["Genotype", "genotype", "Population", "evolve", "feasible_counts"]

Arr = NDArray[Any]


def feasible_counts(spec: DesignSpec) -> list[int]:
    """The numbers of links whose lightest and shortest chain meets the totals."""
    out = []
    for n in range(spec.links[0], spec.links[1] + 1):
        shortest = min(spec.length_catalogue) if spec.length_catalogue else spec.length_bounds[0]
        if n * shortest > spec.total_length * (1 + 1e-12):
            continue
        if spec.total_mass is not None:
            budget = spec.total_mass - spec.payload
            least = n * (min(spec.catalogue) if spec.catalogue else spec.mass_bounds[0])
            if least > budget * (1 + 1e-12):
                continue
        out.append(n)
    return out


@dataclass(frozen=True)
class Genotype:
    """How a point of the unit cube ``[0, 1]^(2p + 1)`` maps to a chain of ``n`` links
    (:mod:`pendula.design._search_kernels`)."""

    spec: DesignSpec
    n: int
    p: int

    @property
    def dim(self) -> int:
        return 2 * self.p + 1

    def kernel_args(self) -> dict[str, Any]:
        s = self.spec
        cnt = np.bincount(np.arange(self.n) % self.p, minlength=self.p).astype(float)
        budget = np.inf if s.total_mass is None else s.total_mass - s.payload
        return {
            "n": self.n, "p": self.p, "cnt": cnt, "mlo": s.mass_bounds[0],
            "mhi": s.mass_bounds[1], "llo": s.length_bounds[0], "lhi": s.length_bounds[1],
            "budget": budget * (1 - 1e-12), "total_length": s.total_length * (1 - 1e-12),
            "catalogue": np.asarray(s.catalogue if s.catalogue is not None else [], float),
            "length_catalogue": np.asarray(
                s.length_catalogue if s.length_catalogue is not None else [], float
            ),
        }  # fmt: skip

    def score(self, U: Arr) -> Arr:
        """Undamped worst level over the band (dB) of each row of ``U``, or infeasible."""
        s = self.spec
        lo, hi = s.band_rad_s
        w = np.array([lo, hi]) if s.mass == "payload" else s.grid()
        return screen(U, self.kernel_args(), s.payload, s.g, s.mass_index(self.n), w,
                      s.guard_rad_s)  # fmt: skip

    def chains(self, U: Arr) -> tuple[Arr, Arr]:
        """Masses and lengths (B, n) of the rows of ``U``."""
        return decode(U, self.kernel_args())


def genotype(spec: DesignSpec, n: int) -> Genotype:
    """The genotype of ``spec``'s form at ``n`` links."""
    p = n if spec.form == "graded" else min(spec.cell, n)
    return Genotype(spec, n, p)


@dataclass
class Population:
    """The outcome of :func:`evolve` at one number of links: the final population and its
    scores (best first), the evaluations spent and the generations run."""

    geno: Genotype
    U: Arr
    scores: Arr
    evaluations: int
    generations: int

    @property
    def best(self) -> float:
        return float(self.scores[0])

    @property
    def feasible(self) -> bool:
        return bool(self.scores[0] < INFEASIBLE)

    def distinct(self, k: int, tol: float = 0.05) -> list[int]:
        """Indices of up to ``k`` feasible members, best first, at least ``tol`` apart
        (max-norm in the cube) from every one taken before."""
        out: list[int] = []
        for i in range(self.U.shape[0]):
            if self.scores[i] >= INFEASIBLE:
                break
            if all(np.max(np.abs(self.U[i] - self.U[j])) > tol for j in out):
                out.append(i)
                if len(out) == k:
                    break
        return out


def evolve(
    geno: Genotype, rng: np.random.Generator, evaluations: int, size: int | None = None,
    deadline: float | None = None, initial: Arr | None = None,
) -> Population:  # fmt: skip
    """JADE on ``geno``'s cube for at most ``evaluations`` scores (and until ``deadline``).

    The population (``size``, default ``max(24, 6 * dim)`` capped at 240) starts from the
    best of a scrambled Sobol screen of four times its size (plus ``initial`` rows)."""
    d = geno.dim
    npop = size or int(min(240, max(24, 6 * d)))
    m = int(2 ** np.ceil(np.log2(4 * npop)))
    sob = qmc.Sobol(d, scramble=True, seed=rng).random(m)
    if initial is not None and initial.size:
        sob = np.vstack((np.clip(initial, 0.0, 1.0), sob))
    f0 = geno.score(sob)
    used = sob.shape[0]
    order = np.argsort(f0, kind="stable")[:npop]
    X, f = sob[order], f0[order]
    mu_f, mu_cr, c, p_best = 0.5, 0.5, 0.1, 0.1
    gen = 0
    while used + npop <= evaluations:
        if deadline is not None and time.perf_counter() > deadline:
            break
        gen += 1
        F = mu_f + 0.1 * rng.standard_cauchy(npop)
        while np.any(F <= 0):
            bad = F <= 0
            F[bad] = mu_f + 0.1 * rng.standard_cauchy(int(bad.sum()))
        F = np.minimum(F, 1.0)
        CR = np.clip(rng.normal(mu_cr, 0.1, npop), 0.0, 1.0)
        top = max(2, int(round(p_best * npop)))
        ranks = np.argsort(f, kind="stable")
        pb = X[ranks[rng.integers(0, top, npop)]]
        r1 = rng.integers(0, npop, npop)
        r2 = rng.integers(0, npop, npop)
        V = X + F[:, None] * (pb - X) + F[:, None] * (X[r1] - X[r2])
        V = np.where(V < 0.0, 0.5 * X, V)  # halfway to the violated bound
        V = np.where(V > 1.0, 0.5 * (X + 1.0), V)
        cross = rng.random((npop, d)) < CR[:, None]
        cross[np.arange(npop), rng.integers(0, d, npop)] = True
        T = np.where(cross, V, X)
        ft = geno.score(T)
        used += npop
        win = ft <= f
        if np.any(ft < f):
            sf, scr = F[ft < f], CR[ft < f]
            mu_cr = (1 - c) * mu_cr + c * float(scr.mean())
            mu_f = (1 - c) * mu_f + c * float((sf**2).sum() / sf.sum())
        X = np.where(win[:, None], T, X)
        f = np.where(win, ft, f)
    order = np.argsort(f, kind="stable")
    return Population(geno, X[order], f[order], used, gen)
