"""Crane isolation: a gap over the trolley's vibration
===================================================

Design a crane chain that isolates its hook load from trolley vibration.

A trolley vibrates at 12-18 Hz (a drive's gear mesh, say). Which mass ratio of a 12-link
chain (0.25 m links, 100 kg load) puts that whole band inside a Bragg gap, with a 5 %
margin, so that the isolation does not rest on the load's inertia alone? Sweep mu, check the
gap and the damped response, save the design with the least mass contrast.

Run: python examples/crane_isolation.py [output folder]
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from pendula import Chain, Damping

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
out.mkdir(parents=True, exist_ok=True)
band = (12.0, 18.0)  # Hz, the trolley's vibration
# Local, physical damping (keeps the gap): pin friction of 0.03 N m s/rad per joint (damping
# ratios 0.8 % and 1.8 % at the gap's edges) and air drag linearised at 1 mm and 15 Hz:
# 5e-4 N s/m on each small mass, 0.012 N s/m on the load (0.25 m^2, C_d = 1). Modal damping
# would be a damper from every mass to the trolley, and fill the gap.
drag = [5e-4] * 11 + [0.012]
damping = Damping(joints=0.03, drag=drag)
best = None
for mu in np.linspace(0.1, 0.9, 17):
    chain = Chain.periodic(12, masses=[2.0, 2.0 * mu], lengths=[0.25], payload=100.0)
    f = np.linspace(*band, 200)
    worst = chain.frequency_response(f, unit="hz", output="acceleration", damping=damping).db.max()
    gaps = chain.band_gaps().hz
    print(
        f"mu = {mu:.2f}: lattice gap {gaps[0][0]:.1f}-{gaps[0][1]:.1f} Hz, "
        f"worst transmissibility in band {worst:.1f} dB"
    )
    covers = gaps[0][0] <= band[0] / 1.05 and gaps[0][1] >= band[1] * 1.05
    if covers and (best is None or mu > best[0]):
        best = (mu, chain)
if best is None:
    raise SystemExit("no mass ratio puts the band inside a gap")
mu, chain = best
print(f"chosen mu = {mu:.2f} (the least contrast whose gap covers the band)")
# The trivial answer: one pendulum of the same length and mass already isolates above its
# resonance, as (w1 / w)^2. What the chain adds is the exponential attenuation in the gap.
single = Chain([chain.masses.sum()], [chain.total_length], payload=chain.payload)
f = np.linspace(*band, 200)
worst_chain = chain.frequency_response(f, unit="hz", output="acceleration", damping=damping)
worst_single = single.frequency_response(
    f, unit="hz", output="acceleration", damping=Damping(joints=0.03, drag=0.012)
)
print(
    f"worst level in {band[0]:g}-{band[1]:g} Hz: chain {worst_chain.db.max():.1f} dB, "
    f"single pendulum of the same length and mass {worst_single.db.max():.1f} dB: "
    f"the chain adds {worst_single.db.max() - worst_chain.db.max():.1f} dB"
)
chain.with_(name=f"crane chain, mu = {mu:.2f}").save(out / "crane_design.toml")
frf = chain.frequency_response(
    np.linspace(0.2, 30, 1500), unit="hz", output="acceleration", damping=damping
)
fig = frf.plot(gaps=list(chain.band_gaps()))
fig.axes[0].axvspan(*band, color="C3", alpha=0.15, label="trolley vibration")
fig.axes[0].legend(fontsize="small")
fig.savefig(out / "crane_design.png", dpi=120)
print(f"wrote {out / 'crane_design.toml'} and {out / 'crane_design.png'}")
