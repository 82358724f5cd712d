"""Benchmark: the quality and the time of ``design_chain``'s default (global) search on
specs of different kinds, beside two baselines run in the same script:

- ``DE``: scipy's ``differential_evolution`` per number of links (a population of 30
  chains, 300 generations, in log masses and lengths within the bounds; the spec's grid
  level with its damping, plus penalties for the totals and for a mode inside the band
  widened by the margin), its best chain polished by pendula's SLSQP (exact gradients);
- ``multistart``: 200 SLSQP starts (pendula's polish) from random chains within the
  bounds and totals, spread over the numbers of links.

Every chain (pendula's and the baselines') is verified the same way: every constraint of
the spec (``constraint_report``) and the worst level by the exact FRF on a fine grid
(``verify_worst``). The single pendulum of the same hook height and hanging mass is the
trivial answer. ``--smoke``: one small spec, tiny sizes (for the test suite).

Run: ``python benchmarks/bench_design.py [--smoke] [--specs crane,tether]``
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import differential_evolution

from pendula import Chain, DesignSpec
from pendula.design.optimize import design
from pendula.design.polish import polish_start
from pendula.design.problem import Problem, modes_rad_s
from pendula.design.search import feasible_counts
from pendula.design.seeds import on_catalogues, project
from pendula.design.verify import constraint_report, verify_worst

sys.path.insert(0, str(Path(__file__).parent))
from _bench import arguments  # noqa: E402

UNDAMPED: dict[str, Any] = {}
GANTRY = DesignSpec.from_file(__file__.rsplit("/", 2)[0] + "/examples/gantry_design.toml")

SPECS: dict[str, tuple[str, DesignSpec]] = {
    "crane": ("heavy load, light chain (issue 21's crane)", DesignSpec(
        band=(3.0, 8.0), payload=100.0, links=(1, 20), mass_bounds=(0.5, 15.0),
        length_bounds=(0.05, 0.6), total_length=2.0, total_mass=160.0)),
    "tether": ("a light tether: a parcel heavier than its chain, band 3:1", DesignSpec(
        band=(3.0, 9.0), payload=5.0, links=(1, 20), mass_bounds=(0.05, 2.5),
        length_bounds=(0.05, 1.0), total_length=1.5, total_mass=8.0)),
    "heavy-chain": ("light load, heavy chain", DesignSpec(
        band=(3.0, 8.0), payload=2.0, links=(1, 12), mass_bounds=(0.2, 5.0),
        length_bounds=(0.05, 0.8), total_length=2.0, total_mass=22.0)),
    "wide": ("a wide band, 2-20 Hz", DesignSpec(
        band=(2.0, 20.0), payload=20.0, links=(1, 12), mass_bounds=(0.2, 10.0),
        length_bounds=(0.03, 0.8), total_length=2.0, total_mass=50.0)),
    "narrow": ("a narrow band, 5-6 Hz", DesignSpec(
        band=(5.0, 6.0), payload=20.0, links=(1, 12), mass_bounds=(0.2, 10.0),
        length_bounds=(0.03, 0.8), total_length=1.0, total_mass=40.0)),
    "many-links": ("many links: 20-30, graded", DesignSpec(
        band=(3.0, 8.0), payload=20.0, links=(20, 30), mass_bounds=(0.1, 5.0),
        length_bounds=(0.02, 0.3), total_length=2.0, total_mass=60.0)),
    "catalogue": ("masses from a catalogue", DesignSpec(
        band=(3.0, 8.0), payload=20.0, links=(2, 10), mass_bounds=(0.2, 8.0),
        length_bounds=(0.05, 0.8), total_length=2.0, total_mass=50.0,
        catalogue=[0.25, 0.5, 1.0, 2.0, 4.0, 8.0])),
    "lengths": ("link lengths from a catalogue (stock rods)", DesignSpec(
        band=(3.0, 8.0), payload=20.0, links=(2, 10), mass_bounds=(0.2, 8.0),
        length_bounds=(0.05, 0.8), total_length=2.0, total_mass=50.0,
        length_catalogue=[0.05, 0.1, 0.15, 0.2, 0.3, 0.5, 0.8])),
    "gantry": ("damped, 10 % margin (examples/gantry_design.toml)", GANTRY),
}  # fmt: skip

SMOKE = DesignSpec(
    band=(3.0, 8.0), payload=20.0, links=(2, 3), mass_bounds=(0.3, 10.0),
    length_bounds=(0.05, 1.0), total_length=2.0, total_mass=40.0,
)  # fmt: skip


def verified(spec: DesignSpec, chain: Chain) -> float:
    """The chain's verified worst level (dB), inf if it breaks a constraint."""
    if not all(c.holds for c in constraint_report(spec, chain)):
        return np.inf
    return verify_worst(spec, chain)[0]


def single_db(spec: DesignSpec) -> float:
    """The single pendulum of the hook height and of the spec's largest hanging mass."""
    m = (spec.total_mass - spec.payload) if spec.total_mass is not None else spec.mass_bounds[1]
    ch = Chain([max(m, 1e-6)], [spec.total_length], payload=spec.payload, g=spec.g)
    return verify_worst(spec, ch)[0]


def _polished(spec: DesignSpec, n: int, m: Any, ell: Any) -> Chain:
    prob = Problem(spec, n, spec.cell if spec.form == "periodic" else None)
    m, ell = on_catalogues(spec, *project(spec, m, ell))
    return polish_start(prob, m, ell, [], 0)[0]


def de_baseline(spec: DesignSpec, gens: int, pop: int, seed: int = 0) -> tuple[float, Chain]:
    """scipy differential_evolution per number of links, then SLSQP (exact gradients)."""
    best: tuple[float, Chain | None] = (np.inf, None)
    budget = None if spec.total_mass is None else spec.total_mass - spec.payload
    lo_g, hi_g = spec.guard_rad_s
    for n in feasible_counts(spec):
        prob = Problem(spec, n, None)
        bounds = [tuple(np.log(spec.mass_bounds))] * n + [tuple(np.log(spec.length_bounds))] * n

        def f(X: Any, n: int = n, prob: Problem = prob) -> Any:
            X = np.atleast_2d(X.T)  # (S, 2n)
            M, L = np.exp(X[:, :n]), np.exp(X[:, n:])
            if spec.catalogue is not None:  # the nearest catalogue mass (in log)
                cat = np.asarray(spec.catalogue)
                M = cat[np.argmin(np.abs(np.log(M[:, :, None] / cat)), axis=2)]
            if spec.length_catalogue is not None:  # the nearest catalogue length (in log)
                lcat = np.asarray(spec.length_catalogue)
                L = lcat[np.argmin(np.abs(np.log(L[:, :, None] / lcat)), axis=2)]
            worst = np.max(prob.batch_levels(M, L), axis=1)
            pen = 100.0 * np.maximum(0.0, L.sum(axis=1) / spec.total_length - 1.0)
            if budget is not None:
                pen += 100.0 * np.maximum(0.0, M.sum(axis=1) / budget - 1.0)
            for i in range(M.shape[0]):
                w = modes_rad_s(M[i], L[i], spec.payload, spec.g)
                if np.any((w >= lo_g) & (w <= hi_g)):
                    pen[i] += 200.0
            return np.where(np.isfinite(worst), worst, 1e3) + pen

        rng = np.random.default_rng(seed + n)
        init = rng.uniform([b[0] for b in bounds], [b[1] for b in bounds], (pop, 2 * n))
        res = differential_evolution(
            f, bounds, maxiter=gens, init=init, tol=0.0, polish=False, seed=seed + n,
            vectorized=True, updating="deferred",
        )  # fmt: skip
        x = res.x
        raw = Chain(*on_catalogues(spec, *project(spec, np.exp(x[:n]), np.exp(x[n:]))),
                    payload=spec.payload)  # fmt: skip
        try:
            ch = _polished(spec, n, np.exp(x[:n]), np.exp(x[n:]))
        except Exception:  # noqa: BLE001 - a failed polish keeps the raw chain
            ch = raw
        for c in (ch, raw):
            w = verified(spec, c)
            if w < best[0]:
                best = (w, c)
    assert best[1] is not None
    return best[0], best[1]


def multistart(spec: DesignSpec, starts: int, seed: int = 0) -> tuple[float, Chain | None]:
    """SLSQP (pendula's polish, exact gradients) from random chains within the bounds."""
    rng = np.random.default_rng(seed)
    counts = feasible_counts(spec)
    best: tuple[float, Chain | None] = (np.inf, None)
    for j in range(starts):
        n = counts[j % len(counts)]
        m = np.exp(rng.uniform(*np.log(spec.mass_bounds), n))
        ell = np.exp(rng.uniform(*np.log(spec.length_bounds), n))
        ell = ell * spec.total_length / ell.sum()
        try:
            ch = _polished(spec, n, m, ell)
        except Exception:  # noqa: BLE001 - a start SLSQP cannot take counts as a miss
            continue
        w = verified(spec, ch)
        if w < best[0]:
            best = (w, ch)
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("--specs", default="", help="comma-separated names (default: all)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--cache", default="", help="JSON file: reuse (and store) the baselines' "
                    "chains, so that pendula alone can be re-measured")  # fmt: skip
    a = arguments(__doc__, ap)  # --smoke; prints the date, cores and load first
    cache: dict[str, Any] = {}
    if a.cache and Path(a.cache).exists():
        cache = json.loads(Path(a.cache).read_text())
    if a.smoke:
        specs = {"smoke": ("a small spec (smoke run)", SMOKE)}
        gens, pop, starts, kw = 3, 8, 4, {"evaluations": 2000, "starts": 2}
    else:
        names = [s for s in a.specs.split(",") if s] or list(SPECS)
        specs = {k: SPECS[k] for k in names}
        gens, pop, starts, kw = 300, 30, 200, {}
    design(replace(SMOKE, links=(2, 2)), evaluations=200, starts=1)  # compile the kernels
    rows = []
    for name, (what, spec) in specs.items():
        t0 = time.perf_counter()
        d = design(spec, seed=a.seed, **kw)
        tp = time.perf_counter() - t0
        if name in cache:  # the stored chains, verified again
            c = cache[name]
            de_ch = Chain(c["de"][0], c["de"][1], payload=spec.payload, g=spec.g)
            de_db, tde = verified(spec, de_ch), c["de_s"]
            ms_ch = Chain(c["ms"][0], c["ms"][1], payload=spec.payload, g=spec.g)
            ms_db, tms = verified(spec, ms_ch), c["ms_s"]
        else:
            t0 = time.perf_counter()
            de_db, de_ch = de_baseline(spec, gens, pop, a.seed)
            tde = time.perf_counter() - t0
            t0 = time.perf_counter()
            ms_db, ms_ch_ = multistart(spec, starts, a.seed)
            tms = time.perf_counter() - t0
            assert ms_ch_ is not None
            ms_ch = ms_ch_
            if a.cache:
                cache[name] = {
                    "de": [de_ch.masses.tolist(), de_ch.lengths.tolist()], "de_s": tde,
                    "ms": [ms_ch.masses.tolist(), ms_ch.lengths.tolist()], "ms_s": tms,
                }  # fmt: skip
                Path(a.cache).write_text(json.dumps(cache))
        s1 = single_db(spec)
        better = min(de_db, ms_db)
        rows.append((name, what, d, tp, de_db, de_ch, tde, ms_db, ms_ch, tms, s1, better))
        print(
            f"{name}: pendula {d.worst_db:.2f} dB ({d.chain.n} links, {tp:.1f} s), DE "
            f"{de_db:.2f} dB ({de_ch.n} links, {tde:.1f} s), multistart {ms_db:.2f} dB "
            f"({ms_ch.n} links, {tms:.1f} s), single pendulum {s1:.2f} dB; "
            f"pendula - better baseline {d.worst_db - better:+.2f} dB, time ratio "
            f"{min(tde, tms) / tp:.1f}x",
            flush=True,
        )
        print("  " + (d.search.line() if d.search else ""), flush=True)
    print()
    print("| spec | kind | pendula (dB, links, s) | DE baseline (dB, links, s) | "
          "multistart (dB, links, s) | single pendulum (dB) | pendula - better baseline (dB) "
          "| pendula over single (dB) |")  # fmt: skip
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, what, d, tp, de_db, de_ch, tde, ms_db, ms_ch, tms, s1, better in rows:
        print(
            f"| {name} | {what} | {d.worst_db:.2f}, {d.chain.n}, {tp:.1f} | {de_db:.2f}, "
            f"{de_ch.n}, {tde:.0f} | {ms_db:.2f}, {ms_ch.n}, {tms:.0f} | "
            f"{s1:.2f} | {d.worst_db - better:+.2f} | {s1 - d.worst_db:+.2f} |"
        )


if __name__ == "__main__":
    main()
