"""Cart excitations: prescribed cart motions with consistent position, velocity and
acceleration (SI units: m, m/s, m/s^2; times in s, frequencies in Hz).

Every excitation knows the band it drives: :meth:`Excitation.max_frequency` is the frequency
(Hz) above which the spectrum of the cart's acceleration stays below ``level`` times its
peak (closed-form envelopes of each shape, on the safe side). The linear integrator chooses
its step from it (see :func:`pendula.simulate`). Every parameter is checked on construction:
a NaN or infinite amplitude, phase or start time raises
:class:`~pendula.core.errors.ParameterError` naming it.

Examples
--------
>>> import numpy as np
>>> from pendula.time.excitations import ToneBurst
>>> b = ToneBurst(f0=2.0, cycles=5, amplitude=0.01)
>>> t = np.linspace(0, 3, 7)
>>> bool(np.allclose(b.position(t)[[0, -1]], 0.0))
True
>>> round(b.max_frequency(), 2)   # Hz: the -60 dB edge of the acceleration spectrum
8.6
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core.errors import ParameterError
from ._excitation import Excitation, check_level, finite, positive, store
from .sampled import Sampled

__all__ = [
    "Excitation",
    "Rest",
    "Harmonic",
    "ToneBurst",
    "Sweep",
    "Pulse",
    "PointToPoint",
    "Sampled",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Rest(Excitation):
    """The cart stays at rest."""

    def max_frequency(self, level: float = 1e-3) -> float:
        check_level(level)
        return 0.0

    def _pva(self, t: Array) -> tuple[Array, Array, Array]:
        z = np.zeros_like(t)
        return z, z.copy(), z.copy()


@dataclass(frozen=True)
class Harmonic(Excitation):
    """``x = amplitude sin(2 pi f t + phase)``."""

    frequency: float
    amplitude: float = 1e-3
    phase: float = 0.0

    def __post_init__(self) -> None:
        store(self, "frequency", positive("frequency", self.frequency))
        store(self, "amplitude", finite("amplitude", self.amplitude))
        store(self, "phase", finite("phase", self.phase))

    def max_frequency(self, level: float = 1e-3) -> float:
        """The tone's frequency."""
        check_level(level)
        return float(self.frequency)

    def _pva(self, t: Array) -> tuple[Array, Array, Array]:
        w = 2 * np.pi * self.frequency
        s, c = np.sin(w * t + self.phase), np.cos(w * t + self.phase)
        a = self.amplitude
        return a * s, a * w * c, -a * w * w * s


@dataclass(frozen=True)
class ToneBurst(Excitation):
    """A Hann-windowed tone burst of ``cycles`` cycles at ``f0`` Hz starting at ``t0``:
    ``x = amplitude sin^2(pi tau / T) sin(2 pi f0 tau)``, ``tau = t - t0``,
    ``T = cycles / f0``. Position, velocity and acceleration are continuous."""

    f0: float
    cycles: float = 5.0
    amplitude: float = 1e-3
    t0: float = 0.0

    def __post_init__(self) -> None:
        store(self, "f0", positive("f0", self.f0))
        store(self, "cycles", positive("cycles", self.cycles))
        store(self, "amplitude", finite("amplitude", self.amplitude))
        store(self, "t0", finite("t0", self.t0))

    @property
    def duration(self) -> float:
        return self.cycles / self.f0

    def max_frequency(self, level: float = 1e-3) -> float:
        """The larger of two envelopes of the acceleration spectrum relative to its peak:
        the Hann window's lobes, ``(f/f0)^2 / (pi k^3)`` at ``k = (f - f0) T`` bins, and the
        tail of the two kinks of the acceleration at the burst's ends (the jerk jumps by
        ``6 a w0 (pi/T)^2``), ``6 f0^2 / (pi N^3 f^2)`` for ``N`` cycles (the lobes hold
        within 12 bins of ``f0``; the tail is taken 10 % wide). Checked against the FFT of
        the burst for 1 to 40 cycles (``tests/test_time_excitations.py``)."""
        lv = check_level(level)
        n = self.cycles
        r = 1.0
        for _ in range(40):  # fixed point of r = 1 + (r^2 / (pi level))^(1/3) / N
            r = 1 + (r * r / (np.pi * lv)) ** (1 / 3) / n
        lobe = r if (r - 1) * n <= 12 else 1.0  # the lobes' envelope holds near f0 only
        tail = 1.1 * float(np.sqrt(6 / (np.pi * n**3 * lv)))
        return float(self.f0 * max(lobe, tail))

    def _pva(self, t: Array) -> tuple[Array, Array, Array]:
        T, w = self.duration, 2 * np.pi * self.f0
        tau = t - self.t0
        on = (tau >= 0) & (tau <= T)
        k = np.pi / T
        win = np.sin(k * tau) ** 2
        dwin = k * np.sin(2 * k * tau)
        ddwin = 2 * k * k * np.cos(2 * k * tau)
        s, c = np.sin(w * tau), np.cos(w * tau)
        a = self.amplitude
        x = a * win * s
        xd = a * (dwin * s + win * w * c)
        xdd = a * (ddwin * s + 2 * dwin * w * c - win * w * w * s)
        return np.where(on, x, 0.0), np.where(on, xd, 0.0), np.where(on, xdd, 0.0)


@dataclass(frozen=True)
class Sweep(Excitation):
    """A frequency sweep ``x = amplitude sin(theta(t))`` from ``f_start`` to ``f_end`` Hz
    over ``duration`` s, ``"linear"`` or ``"log"``; zero after the sweep."""

    f_start: float
    f_end: float
    duration: float
    amplitude: float = 1e-3
    kind: str = "linear"

    def __post_init__(self) -> None:
        store(self, "f_start", positive("f_start", self.f_start))
        store(self, "f_end", positive("f_end", self.f_end))
        store(self, "duration", positive("duration", self.duration))
        store(self, "amplitude", finite("amplitude", self.amplitude))
        if self.kind not in ("linear", "log"):
            raise ParameterError("kind", "'linear' or 'log'", self.kind)

    def max_frequency(self, level: float = 1e-3) -> float:
        """The sweep's top frequency, or where the tail of its abrupt start and end falls to
        ``level`` of the stationary-phase peak ``a w^2 / (2 sqrt(rate))``: the jumps of the
        acceleration ``J`` and of the jerk ``Jk`` at both ends give ``J / w + Jk / w^2``."""
        lv = check_level(level)
        f0, f1, T = self.f_start, self.f_end, self.duration
        rate = abs(f1 - f0) / T if self.kind == "linear" else abs(np.log(f1 / f0)) / T * f1
        rate = max(rate, 1 / T**2)  # a constant tone: peak ~ a w^2 T / 2
        top = max(f0, f1)
        w = 2 * np.pi * top
        peak = abs(self.amplitude) * w * w / (2 * np.sqrt(rate))
        if peak == 0:
            return float(top)
        ends = np.array([0.0, T])
        jump = float(np.abs(self._pva(ends)[2]).sum())
        jerk = float(np.abs(self._jerk(ends)).sum())
        lp = lv * peak  # solve lp w^2 = jump w + jerk
        wt = (jump + np.sqrt(jump * jump + 4 * lp * jerk)) / (2 * lp)
        return float(max(top, 1.25 * wt / (2 * np.pi)))  # the tail taken 25 % wide

    def _phase(self, t: Array) -> tuple[Array, Array, Array, Array]:
        f0, f1, T = self.f_start, self.f_end, self.duration
        tc = np.clip(t, 0, T)
        if self.kind == "linear":
            k = (f1 - f0) / T
            theta = 2 * np.pi * (f0 * tc + k * tc**2 / 2)
            dtheta = 2 * np.pi * (f0 + k * tc)
            return theta, dtheta, np.full_like(tc, 2 * np.pi * k), 0 * tc
        r = np.log(f1 / f0) / T
        if abs(r) < 1e-300:
            return 2 * np.pi * f0 * tc, np.full_like(tc, 2 * np.pi * f0), 0 * tc, 0 * tc
        dtheta = 2 * np.pi * f0 * np.exp(r * tc)
        return 2 * np.pi * f0 * (np.exp(r * tc) - 1) / r, dtheta, r * dtheta, r * r * dtheta

    def _jerk(self, t: Array) -> Array:
        th, d1, d2, d3 = self._phase(t)
        s, c = np.sin(th), np.cos(th)
        return np.asarray(self.amplitude * (-c * d1**3 - 3 * s * d1 * d2 + c * d3))

    def _pva(self, t: Array) -> tuple[Array, Array, Array]:
        T = self.duration
        theta, dtheta, ddtheta, _ = self._phase(t)
        a = self.amplitude
        s, c = np.sin(theta), np.cos(theta)
        on = (t >= 0) & (t <= T)
        x = a * s
        xd = a * c * dtheta
        xdd = a * (-s * dtheta**2 + c * ddtheta)
        return np.where(on, x, 0.0), np.where(on, xd, 0.0), np.where(on, xdd, 0.0)


@dataclass(frozen=True)
class Pulse(Excitation):
    """A broadband Gaussian pulse of the cart's position centred at ``t0``:
    ``x = amplitude exp(-(t - t0)^2 / (2 sigma^2))`` with
    ``sigma = sqrt(2) / (2 pi f_peak)``, so that the acceleration spectrum peaks at
    ``f_peak`` Hz and carries energy from 0 to about twice that (the paper's "wide band
    excitation")."""

    f_peak: float
    amplitude: float = 1e-3
    t0: float | None = None

    def __post_init__(self) -> None:
        store(self, "f_peak", positive("f_peak", self.f_peak))
        store(self, "amplitude", finite("amplitude", self.amplitude))
        if self.t0 is not None:
            store(self, "t0", finite("t0", self.t0))

    @property
    def sigma(self) -> float:
        return float(np.sqrt(2) / (2 * np.pi * self.f_peak))

    @property
    def center(self) -> float:
        return 5 * self.sigma if self.t0 is None else float(self.t0)

    def max_frequency(self, level: float = 1e-3) -> float:
        """Where the acceleration spectrum ``(f/f_peak)^2 exp(1 - (f/f_peak)^2)`` (1 at the
        peak) falls to ``level`` (3.18 ``f_peak`` at 1e-3)."""
        lv = check_level(level)
        r2 = 1.0
        for _ in range(60):  # r^2 = 1 + ln(1/level) + ln(r^2), increasing to the root
            r2 = 1 + np.log(1 / lv) + np.log(max(r2, 1.0))
        return float(self.f_peak * np.sqrt(r2))

    def _pva(self, t: Array) -> tuple[Array, Array, Array]:
        s = self.sigma
        tau = t - self.center
        g = self.amplitude * np.exp(-(tau**2) / (2 * s * s))
        return g, -tau / s**2 * g, (tau**2 / s**4 - 1 / s**2) * g


@dataclass(frozen=True)
class PointToPoint(Excitation):
    """A crane's point-to-point move: trapezoidal velocity profile over ``distance`` m with
    top speed ``v_max`` (m/s) and acceleration ``a_max`` (m/s^2), starting at ``t0``;
    triangular when the distance is too short to reach ``v_max``."""

    continuous_velocity = True

    distance: float
    v_max: float
    a_max: float
    t0: float = 0.0

    def __post_init__(self) -> None:
        store(self, "distance", positive("distance", self.distance))
        store(self, "v_max", positive("v_max", self.v_max))
        store(self, "a_max", positive("a_max", self.a_max))
        store(self, "t0", finite("t0", self.t0))

    @property
    def profile(self) -> tuple[float, float, float]:
        """``(t_accel, t_cruise, top speed)``."""
        ta = self.v_max / self.a_max
        if self.a_max * ta * ta >= self.distance:  # triangular
            ta = float(np.sqrt(self.distance / self.a_max))
            return ta, 0.0, self.a_max * ta
        return ta, (self.distance - self.a_max * ta * ta) / self.v_max, self.v_max

    @property
    def duration(self) -> float:
        ta, tc, _ = self.profile
        return 2 * ta + tc

    def max_frequency(self, level: float = 1e-3) -> float:
        """The acceleration jumps by ``a_max`` four times: its spectrum falls as
        ``4 a_max / (2 pi f)`` against a peak of about ``a_max t_accel``, so it is below
        ``level`` of the peak above ``2 / (pi t_accel level)``."""
        lv = check_level(level)
        return float(2 / (np.pi * self.profile[0] * lv))

    def _pva(self, t: Array) -> tuple[Array, Array, Array]:
        ta, tc, vt = self.profile
        a = self.a_max
        tau = t - self.t0
        x = np.zeros_like(tau)
        xd = np.zeros_like(tau)
        xdd = np.zeros_like(tau)
        p1 = (tau >= 0) & (tau < ta)
        x[p1], xd[p1], xdd[p1] = a * tau[p1] ** 2 / 2, a * tau[p1], a
        x1 = a * ta * ta / 2
        p2 = (tau >= ta) & (tau < ta + tc)
        x[p2], xd[p2] = x1 + vt * (tau[p2] - ta), vt
        x2 = x1 + vt * tc
        p3 = (tau >= ta + tc) & (tau < 2 * ta + tc)
        r = tau[p3] - ta - tc
        x[p3], xd[p3], xdd[p3] = x2 + vt * r - a * r * r / 2, vt - a * r, -a
        x[tau >= 2 * ta + tc] = self.distance
        return x, xd, xdd


def as_excitation(obj: Any) -> Excitation:
    """``None`` -> :class:`Rest`; an :class:`Excitation` as is."""
    if obj is None:
        return Rest()
    if isinstance(obj, Excitation):
        return obj
    raise ParameterError("excitation", "an Excitation (see pendula.time.excitations) or None", obj)
