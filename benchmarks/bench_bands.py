"""Benchmark: band gaps of an n = 10^6 chain from Sturm counts (target < 2 s), beside the
dense alternative's cost extrapolated from n = 2000.

Run: ``python benchmarks/bench_bands.py [--smoke]``
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import scipy.linalg as sla

from pendula import Chain, finite_gaps

sys.path.insert(0, str(Path(__file__).parent))
from _bench import arguments, label  # noqa: E402


def main() -> None:
    smoke = arguments(__doc__).smoke
    big, dense = (10**4, 200) if smoke else (10**6, 2000)
    warm = Chain.from_ratios(2000 if smoke else 30_000, mu=0.25, rho=1e9)
    finite_gaps(warm)  # compile the kernels once (cached on disk afterwards)
    for kw in ({"mu": 0.25}, {"kappa": 0.2}):
        chain = Chain.from_ratios(big, rho=1e8, **kw)
        t0 = time.perf_counter()
        fg = finite_gaps(chain)
        t = time.perf_counter() - t0
        edges = ", ".join(f"{lo / chain.omega0:.5f}-{hi / chain.omega0:.5f}" for lo, hi in fg.edges)
        print(
            f"n={label(big)} {kw}: gaps (Omega) {edges}; {fg.truncation_modes.size} in-gap "
            f"mode(s); {t:.2f} s (target < 2 s)"
        )
    small = Chain.from_ratios(dense, mu=0.25, rho=1e8)
    lin = small.linear()
    t0 = time.perf_counter()
    sla.eigh(np.diag(lin.stiffness), lin.mass_matrix(), eigvals_only=True)
    t = time.perf_counter() - t0
    print(
        f"dense eigh(K, M) at n={dense}: {t:.2f} s; "
        f"at n={label(big)} (n^3 scaling) ~{t * (big / dense) ** 3 / 86400:.3g} days"
    )


if __name__ == "__main__":
    main()
