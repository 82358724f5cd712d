"""Each excitation's band edge (``max_frequency``) against the FFT of its acceleration: above
the edge the spectrum stays below ``level`` of its peak (within the envelopes' slack), and
the edge is not far beyond where the spectrum really falls."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from pendula.time import excitations as ex


def measured_edge(exc: Any, level: float, t_end: float, dt: float) -> float:
    """The highest frequency where the FFT of the acceleration reaches ``level`` of its
    peak (zero padded by the long window)."""
    t = np.arange(-10.0, t_end, dt)
    f, spec = exc.spectrum(t)
    a = np.abs(spec)
    return float(f[a > level * a.max()].max())


CASES = [
    (ex.ToneBurst(f0=1.0, cycles=1), 400.0, 1e-3),
    (ex.ToneBurst(f0=1.0, cycles=3), 400.0, 1e-3),
    (ex.ToneBurst(f0=2.0, cycles=5, t0=1.0), 400.0, 2e-3),
    (ex.ToneBurst(f0=1.0, cycles=10), 400.0, 2e-3),
    (ex.ToneBurst(f0=1.0, cycles=20), 400.0, 2e-3),
    (ex.ToneBurst(f0=1.0, cycles=40), 400.0, 2e-3),
    (ex.Pulse(f_peak=1.0), 400.0, 2e-3),
    (ex.Pulse(f_peak=5.0, t0=2.0), 400.0, 5e-4),
    (ex.Sweep(f_start=0.5, f_end=3.0, duration=4.0), 400.0, 5e-4),
    (ex.Sweep(f_start=0.5, f_end=3.0, duration=4.0, kind="log"), 400.0, 5e-4),
    (ex.PointToPoint(distance=2.0, v_max=0.8, a_max=0.5), 400.0, 5e-4),
]


@pytest.mark.parametrize("level", [1e-2, 1e-3])
@pytest.mark.parametrize(("exc", "t_end", "dt"), CASES, ids=lambda c: repr(c)[:40])
def test_band_edge_against_fft(exc: Any, t_end: float, dt: float, level: float) -> None:
    edge = exc.max_frequency(level)
    truth = measured_edge(exc, level, t_end, dt)
    if truth > 0.4 / dt:  # beyond what the sampling resolves: only an upper check
        assert edge > 0.4 / dt
        return
    # Bounds on a prediction, not tolerances on an error (measured over CASES): edge / truth
    # 0.999-1.79, and the spectrum above the edge at most 1.04 x level (ToneBurst, 20 cycles;
    # the envelopes are bounds only up to that), so 2.5 x level is a 2.4x margin in level.
    assert 0.85 * truth <= edge <= 2.0 * truth
    assert measured_edge(exc, 2.5 * level, t_end, dt) <= edge


def test_band_edges_of_simple_shapes() -> None:
    assert ex.Harmonic(frequency=3.0).max_frequency() == 3.0
    assert ex.Rest().max_frequency() == 0.0
    s = ex.Sampled(np.array([0.0, 0.1, 0.3, 0.4, 0.6]), np.zeros(5))
    assert s.max_frequency() == pytest.approx(5.0)  # Nyquist of the finest spacing
    assert ex.Excitation().max_frequency() == np.inf
    # a lower level never gives a lower edge
    for e in (ex.ToneBurst(f0=1.0), ex.Pulse(f_peak=1.0), ex.PointToPoint(1.0, 1.0, 1.0)):
        assert e.max_frequency(1e-5) > e.max_frequency(1e-3) > e.max_frequency(1e-1)


def test_parameters_are_stored_as_floats() -> None:
    b = ex.ToneBurst(f0=np.float32(2.0), cycles=3, amplitude=1, t0=0)
    assert all(type(x) is float for x in (b.f0, b.cycles, b.amplitude, b.t0))
    assert ex.Harmonic(frequency=1, amplitude=-0.5).amplitude == -0.5  # sign is a phase
