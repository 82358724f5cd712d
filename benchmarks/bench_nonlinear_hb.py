"""Benchmark: harmonic balance of the nonlinear chain (``pendula.nonlinear``).

Prints, from one run:

1. the cost of one Newton step (Jacobian assembly, banded LU, solve) per link against
   ``n`` at 5 harmonics: flat per link is the structure at work (O(n H^3) per step);
2. 200 continuation steps at n = 1000, 5 harmonics (target: under 10 s on this machine),
   with the factorisations and corrector steps they took;
3. beside them at a small n, measured in the same run: a dense harmonic balance (scipy's
   ``root``, ``hybr``, on the same residual with its full Jacobian) and a DOP853 time
   integration (``simulate(..., nonlinear=True)``) from rest until the transient has decayed
   to 1e-6 (the number of periods from the Floquet multipliers); the dense HB's cost per
   Newton-like step extrapolated to n = 1000 as (n B)^3.

BLAS runs on one thread here (``OPENBLAS_NUM_THREADS=1`` unless set): the matrices are
narrow, and a threaded BLAS on a loaded 2-core machine spends more time waiting than
computing (a 90 x 90 banded LU took 70 ms with two threads at load 7, 0.2 ms with one).

Run: ``python benchmarks/bench_nonlinear_hb.py [--smoke]``.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads BLAS

import numpy as np  # noqa: E402

from pendula import Chain, Damping, simulate  # noqa: E402
from pendula.nonlinear._banded import assemble  # noqa: E402
from pendula.nonlinear._setup import start  # noqa: E402
from pendula.nonlinear.continuation import trace  # noqa: E402
from pendula.nonlinear.floquet import multipliers  # noqa: E402
from pendula.nonlinear.newton import Linearization  # noqa: E402
from pendula.nonlinear.system import HBSystem  # noqa: E402
from pendula.time.excitations import Harmonic  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from _bench import arguments, label  # noqa: E402

H = 5


def chain_of(n: int) -> Chain:
    """Case II (masses 1, 0.25), payload 10 masses, 1 m in all."""
    return Chain.periodic(n, masses=[1.0, 0.25], lengths=1.0 / n, payload=10.0)


def damping_of(chain: Chain) -> Damping:
    return Damping(drag=0.05 * chain.point_masses)


def newton_step(s: HBSystem, z: np.ndarray, w: float, a: float) -> tuple[float, float]:
    """Seconds of one Newton step's parts: the factorisation (the Jacobian's blocks, the
    horizontal harmonics eliminated, the reduced band's LU: ``HBSystem.factor``, reusing
    the scratch arrays of the system's previous factorisation, as every step after a
    Newton iteration's first does) and the residual with a solve."""
    t0 = time.perf_counter()
    lu = s.factor(z, w, a)
    t1 = time.perf_counter()
    lu.solve(-s.residual(z, w, a))
    return t1 - t0, time.perf_counter() - t1


def main() -> None:
    args = arguments(__doc__)
    sizes = (20, 100) if args.smoke else (100, 1000, 10_000, 100_000)
    print(f"1. one Newton step, {H} harmonics (block {3 * (2 * H + 1)} unknowns per link):")
    for n in sizes:
        chain = chain_of(n)
        s = HBSystem.from_chain(chain, damping_of(chain), H)
        w = 1.3 * chain.modes(k=1).omega[0]
        z = start(s, w, 1e-3 * chain.total_length).z
        newton_step(s, z, w, 1e-3)  # compile; the scratch arrays
        fac, sol = newton_step(s, z, w, 1e-3)
        tot = fac + sol
        print(f"   n={label(n)}: {tot * 1e3:.1f} ms (factorisation {fac * 1e3:.1f}, residual "
              f"and solve {sol * 1e3:.1f}), {tot / n * 1e6:.0f} us per link")  # fmt: skip

    n = 20 if args.smoke else 1000
    steps = 5 if args.smoke else 200
    chain = chain_of(n)
    s = HBSystem.from_chain(chain, damping_of(chain), H)
    w0 = chain.modes(k=1).omega[0]
    z = start(s, 1.2 * w0, 1e-3).z
    made = [0]
    at = Linearization.at.__func__  # type: ignore[attr-defined]

    def counting(cls, *a, **k):  # type: ignore[no-untyped-def]
        made[0] += 1
        return at(cls, *a, **k)

    Linearization.at = classmethod(counting)  # type: ignore[method-assign, assignment]
    t0 = time.perf_counter()
    br = trace(s, z, 1.2 * w0, 100 * w0, "omega", 1e-3, ds_max=0.02, max_steps=steps, strict=False)
    dt = time.perf_counter() - t0
    Linearization.at = classmethod(at)  # type: ignore[method-assign, assignment]
    k = len(br.omega) - 1
    print(f"2. continuation, n={n}, {H} harmonics: {k} steps in {dt:.2f} s "
          f"({dt / k * 1e3:.0f} ms a step; {made[0]} factorisations, "
          f"{np.mean(br.iterations[1:]):.1f} corrector steps each); "
          f"200 steps: {200 * dt / k:.1f} s (target < 10 s)")  # fmt: skip

    n = 4 if args.smoke else 10
    chain = chain_of(n)
    d = damping_of(chain)
    s = HBSystem.from_chain(chain, d, H)
    w = 1.3 * chain.modes(k=1).omega[0]
    amp = 0.02
    t0 = time.perf_counter()
    sol = start(s, w, amp)
    ours = time.perf_counter() - t0
    from scipy.optimize import root

    def jac(x: np.ndarray) -> np.ndarray:
        ab, kl = assemble(s.jacobian_blocks(x, w, amp), s.width)
        A = np.zeros((s.size, s.size))
        for dd in range(-kl, kl + 1):
            i = np.arange(max(0, -dd), min(s.size, s.size - dd))
            A[i, i + dd] = ab[2 * kl - dd, i + dd]
        return A

    t0 = time.perf_counter()
    dense = root(lambda x: s.residual(x, w, amp), np.zeros(s.size), jac=jac, method="hybr")
    theirs = time.perf_counter() - t0
    agree = np.abs(dense.x - sol.z).max() / np.abs(sol.z).max()
    P = min(3 * 1000 * (2 * H + 1), 600 if args.smoke else 3000)  # a dense LU of size P
    rng = np.random.default_rng(0)
    A = rng.normal(size=(P, P))
    best = np.inf
    for _ in range(3):
        t0 = time.perf_counter()
        np.linalg.solve(A, np.ones(P))
        best = min(best, time.perf_counter() - t0)
    full = 3 * 1000 * (2 * H + 1)
    print(
        f"3. n={n}: banded HB {ours:.3f} s ({sol.iterations} Newton steps); dense HB (scipy "
        f"root, full Jacobian) {theirs:.3f} s, agreeing to {agree:.1e}; one dense LU of "
        f"size {P} {best:.3f} s, so ~{best * (full / P) ** 3:.0f} s per Newton step at "
        f"n = 1000 (size {full})"
    )
    mu = float(np.max(np.abs(multipliers(s, sol.z, w, amp, float(chain.modes().omega[-1])))))
    periods = int(np.ceil(np.log(1e-6) / np.log(mu))) if mu < 1 else 50
    if args.smoke:
        periods = min(periods, 5)
    T = 2 * np.pi / w
    t0 = time.perf_counter()
    simulate(chain, np.arange(0, periods * T, T / 32), Harmonic(w / 2 / np.pi, amp, np.pi / 2),
             nonlinear=True, damping=d)  # fmt: skip
    sim = time.perf_counter() - t0
    print(
        f"   time integration (DOP853) from rest to a 1e-6 transient: {periods} periods "
        f"(|mu| = {mu:.4f}), {sim:.2f} s: {sim / ours:.0f}x the banded HB"
    )


if __name__ == "__main__":
    main()
