"""Benchmark: one fixed-step RK4 step of the nonlinear chain (O(n) through the rod
tensions) against MuJoCo's ``mj_step`` with its RK4 integrator, same chain and step.

Prints, from one run, the ratio at n = 10, 100, 1000 (targets >= 10x, >= 30x, >= 1000x)
and the cost per link per right-hand side at n = 10^5 (target <= 40 ns).

pendula is timed through its public ``simulate(..., nonlinear=True, method="rk4")``, not
the compiled kernels' signatures: one call of ``steps`` substeps, less the same call of one
step (the validation and the top natural frequency computed per call), per step. The
right-hand side's cost is a step's over its four evaluations (the stage updates included,
so an upper bound).

Run: ``python benchmarks/bench_nonlinear.py [--smoke]`` (MuJoCo from
``pip install -e .[bench]``; without it the baseline is skipped).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from pendula import Chain, simulate

sys.path.insert(0, str(Path(__file__).parent))
from _bench import arguments, label, optional  # noqa: E402

REPEAT = 3  # best of three runs, for both sides alike


def _run(chain: Chain, dt: float, steps: int) -> float:
    """Best time of one RK4 call of ``steps`` steps of ``dt`` from 0.1 rad."""
    best = np.inf
    for _ in range(REPEAT):
        t0 = time.perf_counter()
        simulate(chain, [0.0, steps * dt], nonlinear=True, method="rk4", substeps=steps, phi0=0.1)
        best = min(best, time.perf_counter() - t0)
    return best


def per_step_pendula(chain: Chain, dt: float, steps: int) -> float:
    _run(chain, dt, 1)  # compile (cached on disk afterwards)
    full = _run(chain, dt, steps)
    net = (full - _run(chain, dt, 1)) / (steps - 1)
    return net if net > 0 else full / steps  # the overhead's noise swamped the steps


def per_step_mujoco(mujoco, chain: Chain, dt: float, steps: int) -> float:  # type: ignore[no-untyped-def]
    from mujoco_chain import chain_model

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
    args = arguments(__doc__)
    global REPEAT
    if args.smoke:
        REPEAT = 1
    mujoco = optional("mujoco", "MuJoCo mj_step baseline")
    dt = 1e-5
    sizes = ((10, 10), (100, 30)) if args.smoke else ((10, 10), (100, 30), (1000, 1000))
    work = 20_000 if args.smoke else 2_000_000  # link-steps of pendula per timing
    for n, target in sizes:
        chain = Chain.uniform(n, mass=0.1, length=1.0 / n, payload=1.0)
        ours = per_step_pendula(chain, dt, max(work // n, 200))
        line = f"n={n}: pendula RK4 step {ours * 1e6:.2f} us"
        if mujoco is not None:
            theirs = per_step_mujoco(mujoco, chain, dt, max(work // 100 // n, 20))
            line += (
                f", MuJoCo mj_step (RK4) {theirs * 1e6:.1f} us, ratio {theirs / ours:.1f}x "
                f"(target >= {target}x)"
            )
        print(line)
    n = 10**3 if args.smoke else 10**5
    chain = Chain.uniform(n, mass=0.1, length=1.0 / n, payload=1.0)
    t = per_step_pendula(chain, 1e-6, 10 if args.smoke else 100)
    print(
        f"n={label(n)}: RK4 step {t * 1e3:.2f} ms; right-hand side (a quarter of "
        f"the step) {t / 4 / n * 1e9:.1f} ns per link (target <= 40 ns)"
    )


if __name__ == "__main__":
    main()
