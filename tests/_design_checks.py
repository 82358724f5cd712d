"""Independent checks of a designed chain, shared by the design tests: its worst level by the
exact FRF on a fine linear grid (not the optimiser's log grid), and every constraint of the
spec recomputed from the chain itself."""

from __future__ import annotations

import numpy as np

from pendula import Chain, DesignSpec


def fine_worst(spec: DesignSpec, chain: Chain, points: int = 8001) -> tuple[float, float]:
    """``(worst dB, its frequency in spec.unit)`` of the payload's acceleration over the band
    on ``points`` linearly spaced frequencies, exact FRF with the spec's damping."""
    f = np.linspace(*spec.band, points)
    r = chain.frequency_response(
        f, unit=spec.unit, output="acceleration", masses="payload",
        damping=spec.damping_for(chain.n),
    )  # fmt: skip
    i = int(np.argmax(r.db[:, 0]))
    return float(r.db[i, 0]), float(f[i])


def check_within_spec(spec: DesignSpec, chain: Chain, band: tuple[float, float]) -> None:
    """Every bound and total of ``spec`` holds for ``chain`` (to 1e-9 relative: the optimiser's
    constraints are met to round-off), and no mode lies inside ``band`` (Hz)."""
    tol = 1e-9
    assert spec.links[0] <= chain.n <= spec.links[1]
    assert np.all(chain.masses >= spec.mass_bounds[0] * (1 - tol))
    assert np.all(chain.masses <= spec.mass_bounds[1] * (1 + tol))
    assert np.all(chain.lengths >= spec.length_bounds[0] * (1 - tol))
    assert np.all(chain.lengths <= spec.length_bounds[1] * (1 + tol))
    assert chain.total_length <= spec.total_length * (1 + tol)
    if spec.total_mass is not None:
        assert chain.total_mass <= spec.total_mass * (1 + tol)
    lo, hi = band
    assert chain.sturm_count(hi, unit="hz") == chain.sturm_count(lo, unit="hz")
