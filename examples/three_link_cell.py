"""A three-link cell: two gaps and their isolation
===============================================

A chain whose cell has three links: find its two band gaps, check them against the
finite chain and predict the isolation from the complex band structure.

Run: python examples/three_link_cell.py [output folder]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from pendula import Chain, complex_bands, dispersion, finite_gaps

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
out.mkdir(parents=True, exist_ok=True)
chain = Chain.periodic(60, masses=[1.0, 0.4, 0.15], lengths=[0.3, 0.2, 0.1], payload=500.0)
lat = chain.equivalent_lattice()
print(lat)
d = dispersion(chain)
print("lattice gaps (Hz):", [(round(lo, 2), round(hi, 2)) for lo, hi in d.gaps.hz])
fg = finite_gaps(chain)
print(
    "finite chain gaps (Hz):",
    [(round(a / 2 / np.pi, 2), round(b / 2 / np.pi, 2)) for a, b in fg.edges],
)
# isolation predicted from the attenuation per cell, against the finite chain's response
for lo, hi in d.gaps:
    mid = 0.5 * (lo + hi)
    cb = complex_bands(chain, [mid])
    predicted = cb.isolation_db(chain.n // 3)[0]
    ss = chain.frequency_response([mid], output="angle", masses=[1, chain.n])
    measured = 20 * np.log10(abs(ss.response[0, 1] / ss.response[0, 0]))
    print(
        f"at {mid / 2 / np.pi:.2f} Hz: predicted {predicted:.0f} dB over {chain.n // 3} "
        f"cells, the chain's angles fall by {measured:.0f} dB"
    )
fig = d.plot(unit="hz")
fig.savefig(out / "three_link_bands.png", dpi=120)
print(f"wrote {out / 'three_link_bands.png'}")
