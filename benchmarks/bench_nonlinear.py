"""Benchmark: one fixed-step RK4 step of the nonlinear chain (O(n) through the rod
tensions) against MuJoCo's ``mj_step`` with its RK4 integrator, same chain and step.

Prints, from one run, the ratio at n = 10, 100, 1000 (targets >= 10x, >= 30x, >= 1000x)
and the cost per link per right-hand side at n = 10^5 (target <= 40 ns).

Run: ``python benchmarks/bench_nonlinear.py`` (needs ``pip install -e .[bench]``).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from pendula import Chain
from pendula.time._nonlinear import kernels

REPEAT = 3  # best of three runs, for both sides alike

sys.path.insert(0, str(Path(__file__).parent))
from mujoco_chain import chain_model  # noqa: E402


def per_step_pendula(chain: Chain, dt: float, steps: int) -> float:
    rk4 = kernels()["rk4"]
    n = chain.n
    phi0 = np.full(n, 0.1)
    acc = np.zeros(2 * steps + 1)
    args = (chain.point_masses, chain.lengths, chain.g, np.zeros(n))
    rk4(phi0, np.zeros(n), acc[:3], dt, 1, 2, *args)  # compile
    best = np.inf
    for _ in range(REPEAT):
        t0 = time.perf_counter()
        rk4(phi0, np.zeros(n), acc, dt, steps, 2, *args)
        best = min(best, time.perf_counter() - t0)
    return best / steps


def per_step_mujoco(chain: Chain, dt: float, steps: int) -> float:
    import mujoco

    model = chain_model(chain.point_masses, chain.lengths, dt=dt)
    data = mujoco.MjData(model)
    data.qpos[:] = 0.0
    data.qpos[0] = 0.1
    for _ in range(10):
        mujoco.mj_step(model, data)
    best = np.inf
    for _ in range(REPEAT):
        t0 = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(model, data)
        best = min(best, time.perf_counter() - t0)
    return best / steps


def main() -> None:
    dt = 1e-5
    for n, target in ((10, 10), (100, 30), (1000, 1000)):
        chain = Chain.uniform(n, mass=0.1, length=1.0 / n, payload=1.0)
        ours = per_step_pendula(chain, dt, max(20_000 // n, 20) * 10)
        theirs = per_step_mujoco(chain, dt, max(20_000 // n, 20))
        print(
            f"n={n}: pendula RK4 step {ours * 1e6:.2f} us, MuJoCo mj_step (RK4) "
            f"{theirs * 1e6:.1f} us, ratio {theirs / ours:.1f}x (target >= {target}x)"
        )
    n = 10**5
    chain = Chain.uniform(n, mass=0.1, length=1e-5, payload=1.0)
    rhs = kernels()["rhs"]
    phi = np.full(n, 0.01)
    dphi = np.zeros(n)
    work = [np.zeros(n) for _ in range(7)]
    args = (1 / chain.point_masses, 1 / chain.lengths, chain.lengths, chain.g, np.zeros(n))
    rhs(phi, dphi, 0.0, *args, *work)
    reps = 50
    t0 = time.perf_counter()
    for _ in range(reps):
        rhs(phi, dphi, 0.0, *args, *work)
    t = (time.perf_counter() - t0) / reps
    print(
        f"n=1e5: right-hand side {t * 1e3:.2f} ms = {t / n * 1e9:.1f} ns per link (target <= 40 ns)"
    )


if __name__ == "__main__":
    main()
