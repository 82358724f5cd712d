"""Designing a gantry crane's chain for a band
===========================================

Design the chain between a gantry crane's trolley and its hook load (pendula.design).

The trolley vibrates at 3-8 Hz; the hook hangs 2 m below it with a 20 kg load; the chain may
add at most 30 kg, each mass 0.2-8 kg, each link 5-80 cm (examples/gantry_design.toml).
``pendula.design`` searches every number of links globally and finds the graded chain that
minimises the load's worst acceleration over the band, verifies it with the exact FRF on a
fine grid, and compares it with the trivial answer, a single pendulum of the same length and
mass (which already isolates above its resonance as (w1/w)^2), with the uniform chain and
with the best periodic chain.

Why the constraints make it hard: the band is wide (8/3 = 2.7), so a Bragg gap over it needs
a contrast of at least (8/3)^2 = 7 between neighbouring stiffness-to-mass ratios (the
case-II gap runs from sqrt(2) to sqrt(2/mu) omega0), and its lower edge at 3 Hz needs heavy
beads on long links (omega0^2 = g m_t / (l m)), while 2 m of hook height and 30 kg of chain
allow neither many long links nor many heavy beads. The design (printed below with its
modes) resolves it by putting the band in the widest mode-free interval it can make: the
lower modes well below 3 Hz, the next one pushed above 8 Hz, with the heavy beads and long
links at the bounds (the binding constraints). The spec's 10 % frequency margin keeps that
mode at 8.8 Hz, not at the band's edge: without it (the design then has a mode at 8.06 Hz)
2 % mass and 1 % length tolerances put a mode inside the band in about a tenth of the built
chains (6.7 %, measured 2026-12-20 with the global search); with it in none (the tolerance
analysis printed last), for about 0.8 dB of nominal attenuation.

Run: python examples/gantry_design.py [output folder]
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import pendula  # noqa: E402

out = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
out.mkdir(parents=True, exist_ok=True)
here = Path(__file__).parent if "__file__" in globals() else Path.cwd()  # sphinx-gallery: cwd
spec = pendula.DesignSpec.from_file(here / "gantry_design.toml")
t0 = time.perf_counter()
d = pendula.design_chain(spec, seed=0)
print(f"designed in {time.perf_counter() - t0:.1f} s ({d.starts} local optima polished, "
      f"{d.search.evaluations if d.search else 0} chains screened)")  # fmt: skip
for line in d.summary():
    print(line)
print("link  mass (kg)  length (m)")
for i, m, ell in d.table():
    print(f"{i:4d}  {m:9.3f}  {ell:10.3f}")
lo, hi = spec.band
modes = d.chain.modes().hz
print(
    "modes below the band: " + ", ".join(f"{x:.2f}" for x in modes[modes < lo]) + " Hz; "
    f"the next above it: {modes[modes > hi][0]:.2f} Hz"
    if (modes > hi).any()
    else ""
)
print(
    f"a Bragg gap over {lo:g}-{hi:g} Hz needs a contrast of at least {(hi / lo) ** 2:.1f}; "
    "the binding constraints above show what limits the design"
)
tol = pendula.tolerance_analysis(
    d.chain, mass_tol=0.02, length_tol=0.01, band=(lo, hi), unit="hz", samples=2000,
    threshold_db=-50,
)  # fmt: skip
print(
    f"tolerances 2 % mass, 1 % length (2000 samples, undamped): a mode in the band in "
    f"{100 * float((tol.modes_in_band > 0).mean()):.1f} %, yield {100 * tol.yield_fraction:.1f} % "
    f"at -50 dB, 95th percentile of the worst level {tol.percentiles()['worst_db'][95]:.2f} dB"
)
fig = d.plot()
fig.savefig(out / "gantry_design.png", dpi=120)
d.save(out / "gantry_design_chain.toml")
print(f"wrote {out / 'gantry_design.png'} and {out / 'gantry_design_chain.toml'}")
