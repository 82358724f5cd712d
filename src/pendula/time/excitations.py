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
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.errors import ParameterError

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


def _finite(name: str, value: Any) -> float:
    """``value`` as a finite float, or a ParameterError naming ``name``."""
    if isinstance(value, bool):
        raise ParameterError(name, "a finite number", value)
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, "a finite number", value) from None
    if not np.isfinite(x):
        raise ParameterError(name, "a finite number", value)
    return x


def _positive(name: str, value: Any) -> float:
    if isinstance(value, bool):
        raise ParameterError(name, "a finite number > 0", value)
    return v.positive_scalar(name, value)


def _check_level(level: Any) -> float:
    lv = _finite("level", level)
    if not 0 < lv < 1:
        raise ParameterError("level", "in (0, 1) (a fraction of the spectrum's peak)", level)
    return lv


def _set(obj: Any, name: str, value: float) -> None:
    object.__setattr__(obj, name, value)


class Excitation:
    """Base class: a cart motion ``x(t)``. Subclasses define :meth:`_pva` and
    :meth:`max_frequency` (the base class's is ``inf``: an unknown band)."""

    def _pva(self, t: Array) -> tuple[Array, Array, Array]:  # pragma: no cover - abstract
        raise NotImplementedError

    def max_frequency(self, level: float = 1e-3) -> float:
        """Frequency, Hz, above which the cart acceleration's spectrum stays below ``level``
        times its peak (``inf`` when unknown)."""
        _check_level(level)
        return float("inf")

    def position(self, t: ArrayLike) -> Array:
        """Cart position, m."""
        return self._pva(np.asarray(t, dtype=float))[0]

    def velocity(self, t: ArrayLike) -> Array:
        """Cart velocity, m/s."""
        return self._pva(np.asarray(t, dtype=float))[1]

    def acceleration(self, t: ArrayLike) -> Array:
        """Cart acceleration, m/s^2."""
        return self._pva(np.asarray(t, dtype=float))[2]

    def spectrum(
        self, t: ArrayLike, of: str = "acceleration"
    ) -> tuple[Array, NDArray[np.complex128]]:
        """One-sided spectrum of ``of`` ("position", "velocity", "acceleration") sampled on
        the uniform grid ``t``: ``(frequencies in Hz, complex amplitudes * dt)``."""
        tt = np.asarray(t, dtype=float)
        dt = float(tt[1] - tt[0])
        sig = dict(zip(("position", "velocity", "acceleration"), self._pva(tt), strict=True))[of]
        freqs = np.asarray(np.fft.rfftfreq(tt.size, dt), dtype=float)
        return freqs, np.asarray(np.fft.rfft(sig) * dt, dtype=complex)

    def __call__(self, t: ArrayLike) -> Array:
        return self.acceleration(t)


@dataclass(frozen=True)
class Rest(Excitation):
    """The cart stays at rest."""

    def max_frequency(self, level: float = 1e-3) -> float:
        _check_level(level)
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
        _set(self, "frequency", _positive("frequency", self.frequency))
        _set(self, "amplitude", _finite("amplitude", self.amplitude))
        _set(self, "phase", _finite("phase", self.phase))

    def max_frequency(self, level: float = 1e-3) -> float:
        """The tone's frequency."""
        _check_level(level)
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
        _set(self, "f0", _positive("f0", self.f0))
        _set(self, "cycles", _positive("cycles", self.cycles))
        _set(self, "amplitude", _finite("amplitude", self.amplitude))
        _set(self, "t0", _finite("t0", self.t0))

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
        lv = _check_level(level)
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
        _set(self, "f_start", _positive("f_start", self.f_start))
        _set(self, "f_end", _positive("f_end", self.f_end))
        _set(self, "duration", _positive("duration", self.duration))
        _set(self, "amplitude", _finite("amplitude", self.amplitude))
        if self.kind not in ("linear", "log"):
            raise ParameterError("kind", "'linear' or 'log'", self.kind)

    def max_frequency(self, level: float = 1e-3) -> float:
        """The sweep's top frequency, or where the tail of its abrupt start and end falls to
        ``level`` of the stationary-phase peak ``a w^2 / (2 sqrt(rate))``: the jumps of the
        acceleration ``J`` and of the jerk ``Jk`` at both ends give ``J / w + Jk / w^2``."""
        lv = _check_level(level)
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
        _set(self, "f_peak", _positive("f_peak", self.f_peak))
        _set(self, "amplitude", _finite("amplitude", self.amplitude))
        if self.t0 is not None:
            _set(self, "t0", _finite("t0", self.t0))

    @property
    def sigma(self) -> float:
        return float(np.sqrt(2) / (2 * np.pi * self.f_peak))

    @property
    def center(self) -> float:
        return 5 * self.sigma if self.t0 is None else float(self.t0)

    def max_frequency(self, level: float = 1e-3) -> float:
        """Where the acceleration spectrum ``(f/f_peak)^2 exp(1 - (f/f_peak)^2)`` (1 at the
        peak) falls to ``level`` (3.18 ``f_peak`` at 1e-3)."""
        lv = _check_level(level)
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

    distance: float
    v_max: float
    a_max: float
    t0: float = 0.0

    def __post_init__(self) -> None:
        _set(self, "distance", _positive("distance", self.distance))
        _set(self, "v_max", _positive("v_max", self.v_max))
        _set(self, "a_max", _positive("a_max", self.a_max))
        _set(self, "t0", _finite("t0", self.t0))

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
        lv = _check_level(level)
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


class Sampled(Excitation):
    """A user's sampled cart motion: ``values`` of ``kind`` ("position" or "acceleration")
    at times ``t``. Positions are interpolated by a cubic spline (velocity and acceleration
    from its derivatives); accelerations linearly, integrated from rest. Every sample must
    be finite (a NaN raises ParameterError naming its index)."""

    def __init__(self, t: ArrayLike, values: ArrayLike, kind: str = "position") -> None:
        from scipy.interpolate import CubicSpline

        tt = v.finite_array("t", t)
        vals = v.finite_array("values", values)
        if tt.ndim != 1 or vals.shape != tt.shape or tt.size < 4:
            raise ParameterError("t, values", "1-D arrays of the same length >= 4")
        if not np.all(np.diff(tt) > 0):
            raise ParameterError("t", "strictly increasing")
        if kind not in ("position", "acceleration"):
            raise ParameterError("kind", "'position' or 'acceleration'", kind)
        self.kind = kind
        self.t = tt
        if kind == "position":
            self._spline = CubicSpline(tt, vals)
        else:
            from scipy.integrate import cumulative_trapezoid

            vel = cumulative_trapezoid(vals, tt, initial=0.0)
            pos = cumulative_trapezoid(vel, tt, initial=0.0)
            self._acc = vals
            self._vel = vel
            self._pos = pos

    @classmethod
    def from_csv(cls, path: str | Path, kind: str = "position") -> Sampled:
        """Read two columns (time in s, value) from a CSV file.

        One header line is allowed (the first non-empty line, if it is not numeric); blank
        lines and lines starting with ``#`` are skipped. Every other row must hold two finite
        numbers: a NaN, an empty field or text raises ParameterError naming the file and
        line (rows are never dropped silently)."""
        p = Path(path)
        if not p.is_file():
            raise ParameterError("path", "an existing CSV file", str(p))
        try:
            text = p.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            raise ParameterError("path", "a readable UTF-8 CSV file", str(p), str(exc)) from None
        rows: list[tuple[float, float]] = []
        first = True
        for lineno, raw in enumerate(text.splitlines(), start=1):
            line = raw.strip()
            if not line or line.startswith("#"):
                continue
            fields = [f.strip() for f in line.split(",")]
            try:
                row = (float(fields[0]), float(fields[1]))
            except (ValueError, IndexError):
                if first:  # the header
                    first = False
                    continue
                raise ParameterError(f"{p} line {lineno}", "two numbers (t, value)", line) from None
            first = False
            if not np.isfinite(row).all():
                raise ParameterError(f"{p} line {lineno}", "two finite numbers (t, value)", line)
            rows.append(row)
        if len(rows) < 4:
            raise ParameterError("path", "a CSV file of at least 4 rows (t, value)", str(p))
        data = np.array(rows)
        return cls(data[:, 0], data[:, 1], kind=kind)

    def max_frequency(self, level: float = 1e-3) -> float:
        """The Nyquist frequency of the samples, ``1 / (2 min dt)``: the interpolant holds
        nothing the samples resolve above it (its kinks add a tail falling as ``1/f^2``)."""
        _check_level(level)
        return float(0.5 / np.min(np.diff(self.t)))

    def _pva(self, t: Array) -> tuple[Array, Array, Array]:
        inside = (t >= self.t[0]) & (t <= self.t[-1])
        if self.kind == "position":
            tc = np.clip(t, self.t[0], self.t[-1])
            x = self._spline(tc)
            xd = np.where(inside, self._spline(tc, 1), 0.0)
            xdd = np.where(inside, self._spline(tc, 2), 0.0)
            return x, xd, xdd
        x = np.interp(t, self.t, self._pos)
        xd = np.where(inside, np.interp(t, self.t, self._vel), 0.0)
        xdd = np.where(inside, np.interp(t, self.t, self._acc), 0.0)
        return x, xd, xdd

    def __repr__(self) -> str:
        return f"Sampled({self.t.size} samples of {self.kind}, {self.t[0]:g}..{self.t[-1]:g} s)"


def as_excitation(obj: Any) -> Excitation:
    """``None`` -> :class:`Rest`; an :class:`Excitation` as is."""
    if obj is None:
        return Rest()
    if isinstance(obj, Excitation):
        return obj
    raise ParameterError("excitation", "an Excitation (see pendula.time.excitations) or None", obj)
