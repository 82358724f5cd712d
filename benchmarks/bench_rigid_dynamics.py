"""Benchmark: the rigid-body chains' O(n) step (planar and spherical) against Pinocchio's
ABA + RK4, the same chain, in the same run.

For n = 10, 100, 1000 it prints the time of one right-hand side (pendula's articulated-body
kernel vs ``pinocchio.aba``, both called from Python) and of one RK4 step (pendula's
compiled RK4 vs four ABA calls and the RK4 update in NumPy), and their ratios; then the
cost per link of pendula's planar rigid-body RK4 step from n = 100 to 10^5 (flat = O(n)).

Pinocchio's ``Data`` holds its second-order derivative tensors, ``nv^3`` doubles each (about
``64 nv^3`` bytes: 0.5 GB at nv = 200, 64 GB at nv = 1000), so a chain too large for
:data:`MAX_DATA` bytes is not built: its Pinocchio times are extrapolated linearly (ABA is
O(n)) from the largest chain that fits, and marked so.

Run: ``python benchmarks/bench_rigid_dynamics.py`` (needs ``pip install -e .[bench]``).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

from pendula.time import _rigid_jit, _spherical_jit
from pendula.time.bodies import RigidBodies, body_constants

sys.path.insert(0, str(Path(__file__).parent))
from pinocchio_chain import chain_model  # noqa: E402

REPEAT = 3  # best of three, for both sides alike
G = 9.81
MAX_DATA = 2.0e9  # bytes of Pinocchio Data we allow (64 nv^3 measured)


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
    rest = G * np.cumsum(mu[::-1])[::-1]
    if spherical:
        al, be = np.full(n, 0.1), np.full(n, -0.05)
        wk, f, oa, ob = np.zeros((n, _spherical_jit.NW)), np.empty(n), np.empty(n), np.empty(n)
        wa, wd = np.zeros((n, 9)), np.zeros((n, 5))

        def rhs() -> None:
            _spherical_jit.rhs(al, be, z, z, 0.1, 0.2, 0.0, 0.0, mu, ms, inertia, ell, G, z, z,
                               wk, wa, wd, f, oa, ob)  # fmt: skip

        y0, v0 = np.concatenate((al, be)), np.zeros(2 * n)
        acc, vel = np.zeros((2 * steps + 1, 2)), np.zeros((2 * steps + 1, 2))
        kernel = _spherical_jit.rk4
    else:
        y0, v0 = np.full(n, 0.1), np.zeros(n)
        wk, wa, f, out = np.empty((n, 5)), np.empty((n, 5)), np.empty(n), np.empty(n)

        def rhs() -> None:
            _rigid_jit.rhs(y0, z, 0.1, 0.0, mu, ms, inertia, ell, G, z, z, wk, wa, f, out)

        acc, vel = np.zeros(2 * steps + 1), np.zeros(2 * steps + 1)
        kernel = _rigid_jit.rk4
    t_rhs = _best(rhs, max(10, 200_000 // n))
    args = (mu, ms, inertia, ell, G, z, z, rest, 0.0, 2.5)
    kernel(y0, v0, acc[:3], vel[:3], 1e-4, 1, 2, *args)  # compile
    best = np.inf
    for _ in range(REPEAT):
        t0 = time.perf_counter()
        kernel(y0, v0, acc, vel, 1e-4, steps, 2, *args)
        best = min(best, time.perf_counter() - t0)
    return t_rhs, best / steps


def pinocchio_times(n: int, spherical: bool, steps: int) -> tuple[float, float]:
    m, ell, b = _chain(n)
    model, _ = chain_model(m, ell, b, spherical=spherical)
    data = model.createData()
    model.gravity.linear = np.array([-0.1, -0.2 if spherical else 0.0, -G])
    nv = model.nv
    q, v, tau = np.full(nv, 0.05), np.zeros(nv), np.zeros(nv)
    t_rhs = _best(lambda: pin.aba(model, data, q, v, tau), max(10, 200_000 // n))
    h = 1e-4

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


def _largest(spherical: bool) -> int:
    per_link = 2 if spherical else 1
    return int((MAX_DATA / 64) ** (1 / 3)) // per_link


def main() -> None:
    print("n      model      RHS: pendula  Pinocchio  ratio   RK4 step: pendula  Pinocchio  ratio")
    for spherical in (False, True):
        big = _largest(spherical)
        kind = "spherical" if spherical else "planar"
        for n in (10, 100, 1000):
            steps = max(20, 100_000 // n)
            pr, ps = pendula_times(n, spherical, steps)
            note = ""
            if n <= big:
                qr, qs = pinocchio_times(n, spherical, max(10, steps // 10))
            else:
                qr, qs = (x * n / big for x in pinocchio_times(big, spherical, 10))
                note = f"  (Pinocchio extrapolated from n = {big})"
            print(f"{n:<6} {kind:<10} {pr * 1e6:10.2f} us {qr * 1e6:9.2f} us {qr / pr:6.1f}x"
                  f"   {ps * 1e6:12.2f} us {qs * 1e6:9.2f} us {qs / ps:6.1f}x{note}")  # fmt: skip
    print("\npendula rigid-body RK4 step, cost per link (planar; spherical)")
    for n in (100, 1000, 10_000, 100_000):
        steps = max(5, 2_000_000 // n)
        _, p = pendula_times(n, False, steps)
        _, s = pendula_times(n, True, steps)
        print(f"n = {n:<7} {p / n * 1e9:8.1f} ns/link   {s / n * 1e9:8.1f} ns/link")


if __name__ == "__main__":
    main()
