"""Benchmark: rigid-body chains stay O(n): frequency response, Sturm counts and the lowest
modes per link from n = 100 to 10^5, as ratios to the point-mass path in the same run.

Prints, for each n, the time per link and frequency of the payload's response (undamped and
with joint dampers), per link and count of a Sturm count, and per link of the 10 lowest
modes, for a point-mass chain and the same chain with link mass and bob inertia; the last
column is the rigid / point-mass ratio (flat in n means O(n) for both).

Run: ``python benchmarks/bench_rigid.py [--smoke]``
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from pendula import Chain, Damping

sys.path.insert(0, str(Path(__file__).parent))
from _bench import arguments  # noqa: E402


def best(fn, repeat: int = 3) -> float:  # type: ignore[no-untyped-def]
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    smoke = arguments(__doc__).smoke
    nf = 20 if smoke else 200
    repeat = 1 if smoke else 3
    header = f"{'n':>7} {'analysis':<22} {'point ns/link':>14} {'rigid ns/link':>14} {'ratio':>6}"
    print(header)
    for n in (100, 1000) if smoke else (100, 1000, 10_000, 100_000):
        pm = Chain.periodic(n, [1.0, 0.25], 0.1, payload=1e3)
        rg = pm.with_(link_masses=0.02, bob_inertias=np.tile([1e-4, 2e-5], n // 2))
        w = np.linspace(0.1, 3.0, nf) * pm.omega0
        shifts = (np.linspace(0.1, 3.0, 64) * pm.omega0) ** 2
        for c in (pm, rg):  # compile once (cached on disk afterwards)
            c.frequency_response(w[:2])
            c.frequency_response(w[:2], damping=Damping(joints=1e-3))
            c.sturm_count(np.sqrt(shifts[:2]))
            c.modes(k=2)
        cases = {
            "FRF undamped": (lambda c, w=w: c.frequency_response(w, output="position"), nf),
            "FRF joint dampers": (
                lambda c, w=w: c.frequency_response(w, damping=Damping(joints=1e-3)),
                nf,
            ),
            "Sturm counts": (lambda c, s=shifts: c.sturm_count(np.sqrt(s)), shifts.size),
            "10 lowest modes": (lambda c: c.modes(k=10), 1),
        }
        for name, (fn, per) in cases.items():
            tp = best(lambda: fn(pm), repeat) / (n * per) * 1e9  # noqa: B023 - used at once
            tr = best(lambda: fn(rg), repeat) / (n * per) * 1e9  # noqa: B023
            print(f"{n:>7} {name:<22} {tp:>14.2f} {tr:>14.2f} {tr / tp:>6.2f}")


if __name__ == "__main__":
    main()
