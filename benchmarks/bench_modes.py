"""Benchmark: natural frequencies from the tridiagonal form vs a dense generalized eigensolve.

Prints, from one run, the speed-up of ``Chain.modes()`` over ``scipy.linalg.eigh(K, M)``
for all frequencies at n = 1000 and 4000 (targets >= 10x and >= 50x), beside LAPACK's QR
(``dsterf``) on the same tridiagonal form, and the time for the 20 lowest modes of an
n = 10^6 chain (target < 5 s).

Run: ``python benchmarks/bench_modes.py [--smoke]``
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import scipy.linalg as sla
from scipy.linalg import eigh_tridiagonal

from pendula import Chain

sys.path.insert(0, str(Path(__file__).parent))
from _bench import arguments, label  # noqa: E402


def best_of(fn, repeat: int = 3) -> float:  # type: ignore[no-untyped-def]
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    smoke = arguments(__doc__).smoke
    rng = np.random.default_rng(1)
    sizes, big = (((100, 10), (400, 50)), 10**4) if smoke else (((1000, 10), (4000, 50)), 10**6)
    for n, target in sizes:
        chain = Chain(rng.uniform(0.5, 2, n), rng.uniform(0.5, 1.5, n), payload=5.0)
        lin = chain.linear()
        K, M = np.diag(lin.stiffness), lin.mass_matrix()
        t_dense = best_of(lambda K=K, M=M: sla.eigh(K, M, eigvals_only=True), 1 if n > 2000 else 3)
        t_ours = best_of(lambda chain=chain: chain.modes())
        d, e = lin.symmetric_tridiagonal
        t_qr = best_of(lambda d=d, e=e: eigh_tridiagonal(d, e, True, lapack_driver="sterf"))
        w_dense = np.sqrt(sla.eigh(K, M, eigvals_only=True)) if n <= 1000 else None
        err = (
            f", max rel. diff {np.max(np.abs(chain.modes().omega / w_dense - 1)):.1e}"
            if w_dense is not None
            else ""
        )
        print(
            f"all modes, n={n}: pendula {t_ours * 1e3:.1f} ms, dense eigh(K, M) "
            f"{t_dense * 1e3:.0f} ms, ratio {t_dense / t_ours:.0f}x (target >= {target}x){err}"
        )
        print(
            f"    same tridiagonal by LAPACK's QR (dsterf, the fastest LAPACK values-only "
            f"driver): {t_qr * 1e3:.1f} ms, pendula {t_qr / t_ours:.1f}x faster"
        )
    chain = Chain.uniform(big, payload=1e3)
    t = best_of(lambda: chain.modes(k=20), 1)
    print(f"20 lowest modes, n={label(big)}: {t:.2f} s (target < 5 s)")
    t = best_of(lambda: chain.sturm_count(np.linspace(0.1, 2.0, 2) * chain.omega0), 3)
    print(f"Sturm count, n={label(big)}, 2 frequencies: {t * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
