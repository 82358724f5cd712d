"""Benchmark: residual vibration of a shaped move for a chain of n = 10^4 links (target
< 1 s): the 40 lowest modes and their shapes (O(n) per mode), the exact transform of the
shaped cart acceleration at each mode, and the modal sum over two periods after the move
(payload and every mass); the shaper's design (modes over 1 % of the sway); beside it
the shaper's own curve on 10^6 frequencies.

Run: ``python benchmarks/bench_motion.py [--smoke]``
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from pendula import Chain
from pendula.motion import Shaper, residual_sway
from pendula.time.excitations import PointToPoint

sys.path.insert(0, str(Path(__file__).parent))
from _bench import arguments, label  # noqa: E402


def main() -> None:
    smoke = arguments(__doc__).smoke
    n, k, nw = (500, 10, 10**4) if smoke else (10**4, 40, 10**6)
    base = PointToPoint(2.0, 0.5, 0.5)
    warm = Chain.from_ratios(50 if smoke else 500, mu=0.25, rho=1e3)
    residual_sway(warm, Shaper.zvd(1.0).apply(base))  # compile the kernels once
    # a 10 m hoist rope of 20 kg in n = 10^4 links carrying 100 kg (smoke: 1 m, 2 kg)
    chain = Chain.uniform(n, mass=0.002, length=1e-3, payload=100.0)
    t0 = time.perf_counter()
    shaper = Shaper.for_chain(chain, "zvd", excitation=base)
    t_design = time.perf_counter() - t0
    t0 = time.perf_counter()
    md = chain.modes(k=k, shapes=True)
    move = shaper.apply(base)
    r = residual_sway(chain, move, "payload", modes=md)
    r0 = residual_sway(chain, base, "payload", modes=md)
    t = time.perf_counter() - t0
    print(
        f"n={label(n)}, {k} modes: payload residual {r.payload:.3e} m shaped, {r0.payload:.3e} m "
        f"unshaped ({100 * r.payload / r0.payload:.3g} %); {t:.3f} s (target < 1 s)"
    )
    print(f"  design of the {shaper.kind} shaper from the modes: {t_design:.3f} s")
    t0 = time.perf_counter()
    ra = residual_sway(chain, move, "all", modes=md, num=500)
    t = time.perf_counter() - t0
    print(f"  every mass ({label(n)} x 500 times): largest {ra.peak.max():.3e} m; {t:.3f} s")
    w = np.linspace(0.0, 50.0, nw)
    t0 = time.perf_counter()
    shaper.residual_vibration(w)
    print(f"  shaper curve on {label(nw)} frequencies: {time.perf_counter() - t0:.3f} s")


if __name__ == "__main__":
    main()
