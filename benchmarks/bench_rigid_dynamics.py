"""Benchmark: the rigid-body chains' O(n) step (planar and spherical) against Pinocchio's
ABA + RK4, the same chain, in the same run.

For n = 10, 100, 1000 it prints the time of one right-hand side (pendula's articulated-body
kernel vs ``pinocchio.aba``, both called from Python) and of one RK4 step (pendula's
compiled RK4 vs four ABA calls and the RK4 update in NumPy), and their ratios; then the
cost per link of pendula's planar rigid-body RK4 step from n = 100 to 10^5 (flat = O(n)).

pendula's RK4 step is timed through the public ``simulate_rigid`` / ``simulate_spherical``
(``method="rk4"``): one call of ``steps`` substeps less the same call of one step (the
validation and the top-frequency estimate made per call), per step. The right-hand side is
the kernel itself with its work arrays (``_rigid_jit.rhs``, ``_spherical_jit.rhs``), as
Pinocchio's ``aba`` is called, which ``tests/test_benchmarks.py`` keeps running.

Pinocchio's ``Data`` holds its second-order derivative tensors, ``nv^3`` doubles each (about
``64 nv^3`` bytes: 0.5 GB at nv = 200, 64 GB at nv = 1000), so a chain too large for
:data:`MAX_DATA` bytes is not built: its Pinocchio times are extrapolated linearly (ABA is
O(n)) from the largest chain that fits, and marked so.

Run: ``python benchmarks/bench_rigid_dynamics.py [--smoke]`` (Pinocchio from ``pip install
-e .[bench]``; without it the baseline is skipped and pendula's times are printed alone).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from pendula import Chain, simulate_rigid, simulate_spherical
from pendula.time import _rigid_jit, _spherical_jit
from pendula.time.bodies import RigidBodies, body_constants

sys.path.insert(0, str(Path(__file__).parent))
from _bench import arguments, optional  # noqa: E402

REPEAT = 3  # best of three, for both sides alike
G = 9.81
H = 1e-4  # the RK4 step, s
MAX_DATA = 2.0e9  # bytes of Pinocchio Data we allow (64 nv^3 measured)
pin = None  # pinocchio, when installed (main)


def _chain(n: int) -> tuple[np.ndarray, np.ndarray, RigidBodies]:
    rng = np.random.default_rng(n)
    m = rng.uniform(0.5, 1.5, n)
    m[-1] += 5.0
    ell = rng.uniform(0.05, 0.2, n)
    b = RigidBodies.of(n, 0.2 * m, 0.5, 1e-4, 1e-5)
    return m, ell, b


def _best(fn, calls: int) -> float:  # type: ignore[no-untyped-def]
    fn()
    best = np.inf
    for _ in range(REPEAT):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, time.perf_counter() - t0)
    return best / calls


def pendula_times(n: int, spherical: bool, steps: int) -> tuple[float, float]:
    m, ell, b = _chain(n)
    mu, ms, inertia = body_constants(b, m, ell)
    z = np.zeros(n)
    if spherical:
        al, be = np.full(n, 0.1), np.full(n, -0.05)
        wk, f, oa, ob = np.zeros((n, _spherical_jit.NW)), np.empty(n), np.empty(n), np.empty(n)
        wa, wd = np.zeros((n, 9)), np.zeros((n, 5))

        def rhs() -> None:
            _spherical_jit.rhs(al, be, z, z, 0.1, 0.2, 0.0, 0.0, mu, ms, inertia, ell, G, z, z,
                               wk, wa, wd, f, oa, ob)  # fmt: skip

        sim = simulate_spherical
        init = {"alpha0": 0.1, "beta0": -0.05}
    else:
        phi = np.full(n, 0.1)
        wk, wa, f, out = np.empty((n, 5)), np.empty((n, 5)), np.empty(n), np.empty(n)

        def rhs() -> None:
            _rigid_jit.rhs(phi, z, 0.1, 0.0, mu, ms, inertia, ell, G, z, z, wk, wa, f, out)

        sim = simulate_rigid
        init = {"phi0": 0.1}
    t_rhs = _best(rhs, max(10, 200_000 // n))
    chain = Chain(m, ell, g=G)

    def run(k: int) -> float:
        best = np.inf
        for _ in range(REPEAT):
            t0 = time.perf_counter()
            sim(chain, [0.0, k * H], bodies=b, method="rk4", substeps=k, **init)
            best = min(best, time.perf_counter() - t0)
        return best

    run(1)  # compile (cached on disk afterwards)
    full = run(steps)
    net = (full - run(1)) / (steps - 1)
    return t_rhs, net if net > 0 else full / steps  # the overhead's noise swamped the steps


def pinocchio_times(n: int, spherical: bool, steps: int) -> tuple[float, float]:
    from pinocchio_chain import chain_model

    m, ell, b = _chain(n)
    model, _ = chain_model(m, ell, b, spherical=spherical)
    data = model.createData()
    model.gravity.linear = np.array([-0.1, -0.2 if spherical else 0.0, -G])
    nv = model.nv
    q, v, tau = np.full(nv, 0.05), np.zeros(nv), np.zeros(nv)
    t_rhs = _best(lambda: pin.aba(model, data, q, v, tau), max(10, 200_000 // n))
    h = H

    def step() -> None:
        nonlocal q, v
        k1 = pin.aba(model, data, q, v, tau)
        v2 = v + 0.5 * h * k1
        k2 = pin.aba(model, data, q + 0.5 * h * v, v2, tau)
        v3 = v + 0.5 * h * k2
        k3 = pin.aba(model, data, q + 0.5 * h * v2, v3, tau)
        v4 = v + h * k3
        k4 = pin.aba(model, data, q + h * v3, v4, tau)
        q = q + h / 6 * (v + 2 * v2 + 2 * v3 + v4)
        v = v + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    return t_rhs, _best(step, steps)


def _largest(spherical: bool, max_data: float) -> int:
    per_link = 2 if spherical else 1
    return int((max_data / 64) ** (1 / 3)) // per_link


def main() -> None:
    global REPEAT, pin
    smoke = arguments(__doc__).smoke
    # smoke: a Data limit of 60 planar (30 spherical) dofs, so n = 100 takes the extrapolation
    max_data, work = (64 * 60.0**3, 2000) if smoke else (MAX_DATA, 100_000)
    if smoke:
        REPEAT = 1
    pin = optional("pinocchio", "Pinocchio ABA baseline", "pin")
    print("n      model      RHS: pendula  Pinocchio  ratio   RK4 step: pendula  Pinocchio  ratio")
    for spherical in (False, True):
        big = _largest(spherical, max_data)
        kind = "spherical" if spherical else "planar"
        for n in (10, 100) if smoke else (10, 100, 1000):
            steps = max(20, work // n)
            pr, ps = pendula_times(n, spherical, steps)
            if pin is None:
                print(f"{n:<6} {kind:<10} {pr * 1e6:10.2f} us {'-':>12} {'-':>6}"
                      f"   {ps * 1e6:12.2f} us {'-':>12} {'-':>6}")  # fmt: skip
                continue
            note = ""
            if n <= big:
                qr, qs = pinocchio_times(n, spherical, max(10, steps // 10))
            else:
                qr, qs = (x * n / big for x in pinocchio_times(big, spherical, 10))
                note = f"  (Pinocchio extrapolated from n = {big})"
            print(f"{n:<6} {kind:<10} {pr * 1e6:10.2f} us {qr * 1e6:9.2f} us {qr / pr:6.1f}x"
                  f"   {ps * 1e6:12.2f} us {qs * 1e6:9.2f} us {qs / ps:6.1f}x{note}")  # fmt: skip
    print("\npendula rigid-body RK4 step, cost per link (planar; spherical)")
    for n in (100, 1000) if smoke else (100, 1000, 10_000, 100_000):
        steps = max(20, 40 * work // n)
        _, p = pendula_times(n, False, steps)
        _, s = pendula_times(n, True, steps)
        print(f"n = {n:<7} {p / n * 1e9:8.1f} ns/link   {s / n * 1e9:8.1f} ns/link")


if __name__ == "__main__":
    main()
