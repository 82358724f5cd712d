"""A large swing: nonlinear against linear
=======================================

A large swing: the full nonlinear equations against the linear model, and energy
conservation with the cart at rest.

Run: python examples/nonlinear_swing.py [output folder]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from pendula import Chain

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
out.mkdir(parents=True, exist_ok=True)
chain = Chain.periodic(4, masses=[0.5, 0.2], lengths=[0.3, 0.2], payload=1.0)
t = np.linspace(0, 10, 2001)
for deg in (1, 30, 60):
    phi0 = np.radians(deg)
    lin = chain.simulate(t, phi0=phi0)
    non = chain.simulate(t, phi0=phi0, nonlinear=True, rtol=1e-10, atol=1e-12)
    diff = np.abs(non.angles - lin.angles).max() / phi0
    print(
        f"{deg:2d} deg: nonlinear vs linear, max difference {100 * diff:.2f} % of the "
        f"amplitude; energy drift {non.energy_drift():.1e}"
    )
fig = non.snapshots([0.0, 0.5, 1.0, 1.5])
fig.savefig(out / "nonlinear_swing.png", dpi=120)
non.animate(str(out / "nonlinear_swing.gif"), fps=20, every=20)
print(f"wrote {out / 'nonlinear_swing.png'} and {out / 'nonlinear_swing.gif'}")
