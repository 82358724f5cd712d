"""Benchmark: 10^4 tolerance samples of an n = 100 chain (target < 5 s) beside a plain loop
over Chain objects in the same run (the ratio), and the Lyapunov exponent of an n = 10^6
random chain at 1000 frequencies (target < 10 s).

Run: ``python benchmarks/bench_tolerance.py [--smoke]``
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from pendula import Chain, disorder_lyapunov, random_chain, tolerance_analysis

sys.path.insert(0, str(Path(__file__).parent))
from _bench import arguments, label  # noqa: E402

BAND = (1.7, 2.6)
POINTS = 200


def main() -> None:
    smoke = arguments(__doc__).smoke
    samples, loop_n, big, nf = (200, 10, 10**4, 50) if smoke else (10_000, 200, 10**6, 1000)
    chain = Chain.from_ratios(100, mu=0.25, rho=1e3)
    # compile the kernels once (cached on disk afterwards)
    tolerance_analysis(chain, 0.02, 0.01, samples=4, band=BAND, unit="Omega", points=POINTS)
    disorder_lyapunov(chain, [1.0, 2.0], "Omega", mass_disorder=0.1, links=1000)

    t0 = time.perf_counter()
    res = tolerance_analysis(chain, 0.02, 0.01, samples=samples, band=BAND, unit="Omega",
                             points=POINTS, threshold_db=-400)  # fmt: skip
    t_mc = time.perf_counter() - t0
    pct = res.percentiles()["worst_db"]
    print(
        f"tolerance, n=100, {samples} samples x {POINTS} frequencies + gap edges: {t_mc:.2f} s "
        f"(target < 5 s); worst dB p5/p50/p95 {pct[5]:.1f}/{pct[50]:.1f}/{pct[95]:.1f}, "
        f"yield at -400 dB {res.yield_fraction:.3f}"
    )
    w = res.frequencies * chain.omega0
    t0 = time.perf_counter()
    for s in range(loop_n):
        c = Chain(res.masses[s], res.lengths[s], payload=chain.payload)
        c.frequency_response(w, "rad/s", "acceleration").db.max()
        c.modes()
    t_loop = (time.perf_counter() - t0) * samples / loop_n
    print(
        f"plain loop over Chain objects (frequency_response + modes), {loop_n} samples "
        f"scaled to {samples}: {t_loop:.1f} s; ratio {t_loop / t_mc:.0f}x"
    )

    base = Chain.from_ratios(2, mu=0.25, rho=1e3)
    rc = random_chain(base, big, mass_disorder=0.1, seed=1)
    f = np.linspace(0.05, 3.5, nf)
    from pendula import lyapunov_exponent

    t0 = time.perf_counter()
    ls = lyapunov_exponent(rc, f, "Omega")
    t_ly = time.perf_counter() - t0
    print(
        f"Lyapunov exponent, n={label(big)}, {nf} frequencies: {t_ly:.2f} s (target < 10 s); "
        f"gamma range {ls.gamma.min():.2e}..{ls.gamma.max():.3f} Np/link"
    )


if __name__ == "__main__":
    main()
