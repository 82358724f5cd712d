"""Benchmark: frequency response by batched tridiagonal solves vs dense solves and
python-control.

Prints, from one run, the speed-up over a dense per-frequency ``numpy.linalg.solve`` and over
``control.frequency_response`` at n = 1000 and 1000 frequencies (target >= 1000x), and the
time for the payload output of an n = 10^6 chain at 1000 frequencies (target < 20 s).

Run: ``python benchmarks/bench_frf.py [--smoke]`` (python-control from ``pip install -e
.[bench]``; without it that baseline is skipped).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from pendula import Chain

sys.path.insert(0, str(Path(__file__).parent))
from _bench import arguments, label, optional  # noqa: E402


def timed(fn):  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def main() -> None:
    smoke = arguments(__doc__).smoke
    control = optional("control", "python-control baseline", "control")
    from pendula import to_control

    n, nf, big_n = (100, 50, 10**4) if smoke else (1000, 1000, 10**6)
    chain = Chain.from_ratios(n, mu=0.25, rho=1e3)
    Om = np.linspace(0.05, 3.5, nf)
    w = Om * chain.omega0
    chain.frequency_response(w[:2])  # compile once (cached on disk afterwards)
    t_ours, r = timed(lambda: chain.frequency_response(w, output="angle", input="acceleration"))
    lin = chain.linear()
    M, K, f = lin.mass_matrix(), np.diag(lin.stiffness), lin.forcing
    # the dense baselines are timed on a subset and scaled to nf frequencies
    sub = 5 if smoke else 20
    t_dense, ref = timed(
        lambda: np.array([np.linalg.solve(K - wi**2 * M, f)[-1] for wi in w[:sub]])
    )
    t_dense *= nf / sub
    err = np.max(np.abs(r.response[:sub, 0] - ref) / np.abs(ref))
    print(f"n={n}, {nf} frequencies: pendula {t_ours * 1e3:.1f} ms")
    print(
        f"  dense numpy.linalg.solve: {t_dense:.1f} s -> ratio {t_dense / t_ours:.0f}x "
        f"(target >= 1000x; max rel. diff {err:.1e})"
    )
    if control is not None:
        ss = to_control(chain, "angle", n)
        t_ctrl, _ = timed(lambda: control.frequency_response(ss, w[:sub]))
        t_ctrl *= nf / sub
        print(
            f"  python-control frequency_response: {t_ctrl:.1f} s -> ratio "
            f"{t_ctrl / t_ours:.0f}x (target >= 1000x)"
        )
    big = Chain.from_ratios(big_n, mu=0.25, rho=1e3)
    wb = np.linspace(0.05, 3.5, nf) * big.omega0
    t_big, _ = timed(lambda: big.frequency_response(wb, output="acceleration"))
    print(f"n={label(big_n)}, {nf} frequencies, payload output: {t_big:.1f} s (target < 20 s)")


if __name__ == "__main__":
    main()
