"""The isolation limits of the crane example and the paper's case II (docs/nonlinear.md) and
their independent checks, as measured for the guide (about 25 min on this 2-core machine).

For each example (drag 0.02 m_i N s/m, -20 dB over a band inside the gap):

1. ``isolation_limit`` bisected to 0.5 % at 5 and 9 harmonics;
2. the branch at the limit across the band: every point's Floquet stability;
3. above the limit: the largest multiplier just before and after the fold (it crosses +1);
4. DOP853 from rest with the shake ramped up smoothly at the band's top, at the limit and
   above it: the payload's harmonics (Hann projection) against the balance;
5. the amplitude continuation at the band's top: where it folds.

Run: ``python benchmarks/isolation_limits.py [crane|case2]``; ``--smoke`` runs only the
crane's amplitude continuation at the band's top (step 5, seconds), so that the suite's
smoke run keeps the script's code paths alive.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from pendula import (
    Damping,
    isolation_limit,
    load_chain,
    nonlinear_amplitude_response,
    nonlinear_frequency_response,
    simulate,
)
from pendula.core.units import to_rad_s
from pendula.nonlinear._setup import start
from pendula.nonlinear.continuation import trace
from pendula.nonlinear.floquet import multipliers
from pendula.nonlinear.system import HBSystem
from pendula.time._excitation import Excitation

ROOT = Path(__file__).resolve().parents[1]
CASES = {  # file, band, unit, bracket for the search, an amplitude above the limit
    "crane": ("crane.toml", (12.0, 18.0), "hz", (2e-3, 3e-2), 7.6e-3),
    "case2": ("case2.toml", (1.7, 2.6), "Omega", (1e-3, 3e-2), 4.8e-3),
}


class Ramped(Excitation):
    """``x = A e(t) cos(omega t)``, ``e`` a raised cosine from 0 to 1 over ``ramp`` s."""

    def __init__(self, amplitude: float, omega: float, ramp: float) -> None:
        self.a, self.w, self.r = amplitude, omega, ramp

    def _pva(self, t):  # type: ignore[no-untyped-def]
        t = np.asarray(t, dtype=float)
        k, on = np.pi / self.r, t < self.r
        e = np.where(on, 0.5 * (1 - np.cos(k * t)), 1.0)
        de = np.where(on, 0.5 * k * np.sin(k * t), 0.0)
        dde = np.where(on, 0.5 * k * k * np.cos(k * t), 0.0)
        c, s, w = np.cos(self.w * t), np.sin(self.w * t), self.w
        a = self.a
        return a * e * c, a * (de * c - e * w * s), a * (dde * c - 2 * de * w * s - e * w * w * c)


def ramped_payload(chain, damping, omega, amp, ramp=20.0, hold=20.0, window=10.0):  # type: ignore[no-untyped-def]
    """DOP853 from rest: the payload's complex harmonics 1..3 (m) over the last ``window``
    s (Hann-weighted projection) and its RMS over that window."""
    T = 2 * np.pi / omega
    M = 32
    t = np.arange(int(round((ramp + hold) / T)) * M + 1) * (T / M)
    sim = simulate(chain, t, Ramped(amp, omega, ramp), nonlinear=True, damping=damping,
                   rtol=1e-10, atol=1e-13)  # fmt: skip
    x = sim.positions[:, -1]
    sel = t >= t[-1] - window
    ts, xs = t[sel], x[sel]
    hann = np.sin(np.pi * (ts - ts[0]) / (ts[-1] - ts[0])) ** 2
    c = np.array([2 * np.sum(hann * xs * np.exp(-1j * k * omega * ts)) / hann.sum()
                  for k in (1, 2, 3)])  # fmt: skip
    return c, float(np.std(xs))


def main(name: str) -> None:
    fname, (lo, hi), unit, (a0, a1), above = CASES[name]
    chain = load_chain(ROOT / "examples" / fname)
    d = Damping(drag=0.02 * chain.point_masses)
    w_lo, w_hi = (float(x) for x in to_rad_s([lo, hi], unit, chain.omega0))
    print(f"{name}: band {lo:g}-{hi:g} {unit}, -20 dB")
    lims = {}
    for H in (5, 9):
        t0 = time.time()
        s0, s1 = (a0, a1) if H == 5 else (0.8 * lims[5].amplitude, 1.2 * lims[5].amplitude)
        lim = isolation_limit(chain, (lo, hi), -20.0, unit=unit, harmonics=H, damping=d,
                              start=s0, stop=s1, rtol=0.005)  # fmt: skip
        lims[H] = lim
        print(f"  {H} harmonics: {lim!r} ({time.time() - t0:.0f} s)")
    a = lims[5].amplitude
    r = nonlinear_frequency_response(chain, np.linspace(lo, hi, 41), [a], harmonics=5,
                                     unit=unit, damping=d, stability=True).branches[0]  # fmt: skip
    print(f"  at {a:.4g} m: {r.omega.size} points, all stable {bool(r.stable.all())}, max|mu| "
          f"{r.max_multiplier.min():.5f}..{r.max_multiplier.max():.5f}, smallest tension "
          f"{r.min_tension.min():.3f}, worst {r.total_db.max():.2f} dB")  # fmt: skip
    s = HBSystem.from_chain(chain, d, 5)
    br = trace(s, start(s, w_lo, above).z, w_lo, w_hi, "omega", above, ds_max=1 / 40,
               max_steps=400, strict=False)  # fmt: skip
    k = int(br.folds[0])
    top = float(chain.modes().omega[-1])
    mu = [float(np.max(np.abs(multipliers(s, br.z[i], br.omega[i], above, top))))
          for i in (k - 1, k + 2)]  # fmt: skip
    print(f"  at {above:g} m the branch folds at {br.omega[k]:.5g} rad/s: max|mu| "
          f"{mu[0]:.5f} before, {mu[1]:.4f} after")  # fmt: skip
    for amp in (a, above):
        c, rms = ramped_payload(chain, d, w_hi, amp)
        line = f"  DOP853 ramped from rest at {amp:.4g} m: payload RMS / A {rms / amp:.3g}"
        if amp == a:
            hb = nonlinear_frequency_response(chain, [w_lo, w_hi], [amp], harmonics=9,
                                              damping=d, stability=False)  # fmt: skip
            c_hb = hb.branches[0].harmonics[-1][1]
            line += (f", first harmonic {20 * np.log10(abs(c[0]) / amp):.2f} dB, off the "
                     f"balance's (9 harmonics) by {abs(c[0] - c_hb) / abs(c_hb):.2g}")  # fmt: skip
        print(line)
    ar = nonlinear_amplitude_response(chain, hi, [1e-3, above], harmonics=5, unit=unit,
                                      damping=d, stability=False)  # fmt: skip
    print(f"  amplitude continuation at {hi:g} {unit}: folds at {ar.fold_amplitudes} m")


def smoke() -> None:
    fname, (lo, hi), unit, _, above = CASES["crane"]
    chain = load_chain(ROOT / "examples" / fname)
    ar = nonlinear_amplitude_response(chain, hi, [1e-3, above], harmonics=5, unit=unit,
                                      damping=Damping(drag=0.02 * chain.point_masses),
                                      stability=False)  # fmt: skip
    print(f"crane, amplitude continuation at {hi:g} {unit}: folds at {ar.fold_amplitudes} m")


if __name__ == "__main__":
    args = sys.argv[1:]
    if args == ["--smoke"]:
        smoke()
        sys.exit(0)
    bad = [a for a in args if a not in CASES]
    if bad:
        sys.exit(
            f"isolation_limits.py: unknown case {bad[0]!r} (one of {', '.join(CASES)}, or --smoke)"
        )
    for case in args or list(CASES):
        main(case)
