"""Benchmark: design of a 20-link graded chain (target < 30 s), and the same optimisation
with finite-difference gradients (SLSQP's own differences of the constraints) as the
baseline, measured in the same run.

Run: ``python benchmarks/bench_design.py``
"""

from __future__ import annotations

import time

import numpy as np

from pendula import DesignSpec
from pendula.design.optimize import design
from pendula.design.problem import Problem

SPEC = DesignSpec(
    band=(3.0, 8.0), payload=20.0, links=(20, 20), mass_bounds=(0.1, 5.0),
    length_bounds=(0.02, 0.3), total_length=2.0, total_mass=60.0,
    damping={"joints": 0.03, "drag": 5e-4, "payload_drag": 0.012},
)  # fmt: skip


def main() -> None:
    design(DesignSpec(**{**SPEC.__dict__, "links": (3, 3)}), starts=1)  # compile the kernels
    t0 = time.perf_counter()
    d = design(SPEC)
    t_adj = time.perf_counter() - t0
    print(f"20-link graded design, exact adjoint gradients: {t_adj:.1f} s (target < 30 s)")
    print(f"  {d!r}; {d.starts} starts, {d.evaluations} evaluations")
    # one gradient of the grid levels: adjoint vs finite differences
    prob = Problem(SPEC, 20, None)
    z = prob.pack(d.chain.masses, d.chain.lengths)
    reps = 20
    t0 = time.perf_counter()
    for _ in range(reps):
        _, J = prob.levels(z)
    t_grad = (time.perf_counter() - t0) / reps
    t0 = time.perf_counter()
    h = 1e-6
    base, _ = prob.levels(z, gradient=False)
    Jfd = np.empty_like(J)
    for i in range(z.size):
        zp = z.copy()
        zp[i] += h
        Jfd[:, i] = (prob.levels(zp, gradient=False)[0] - base) / h
    t_fd = time.perf_counter() - t0
    err = np.max(np.abs(Jfd - J)) / np.max(np.abs(J))
    print(f"  one Jacobian ({J.shape[0]} frequencies x {J.shape[1]} parameters): adjoint "
          f"{t_grad * 1e3:.1f} ms, forward differences {t_fd * 1e3:.1f} ms -> ratio "
          f"{t_fd / t_grad:.0f}x (max rel. diff {err:.1e})")  # fmt: skip
    t0 = time.perf_counter()
    dfd = design(SPEC, analytic=False)
    t_fdd = time.perf_counter() - t0
    print(
        f"  the same design with finite-difference gradients: {t_fdd:.1f} s -> ratio "
        f"{t_fdd / t_adj:.1f}x; worst {dfd.worst_db:.2f} dB (adjoint {d.worst_db:.2f} dB)"
    )


if __name__ == "__main__":
    main()
