"""Shaped cart motions and the exact Laplace transforms of cart accelerations.

A :class:`ShapedExcitation` is the sum of delayed, scaled copies of a base excitation; a
:class:`PiecewiseAcceleration` is a move given by its acceleration on a uniform grid (the
time-optimal moves). Both are :class:`~pendula.time.excitations.Excitation` objects, so
``chain.simulate`` runs them unchanged.

:func:`acceleration_transform` gives ``F(p) = integral a(t) exp(-p t) dt`` exactly for
point-to-point moves, sampled motions (their accelerations are piecewise linear), piecewise
accelerations and shaped versions of these (``F_shaped(p) = F(p) sum A_i exp(-p t_i)``).

>>> from pendula.time.excitations import PointToPoint
>>> from pendula.motion import Shaper
>>> move = Shaper.zv(2.0).apply(PointToPoint(1.0, 0.5, 0.5))
>>> round(float(move.position(100.0)), 12), round(move.duration, 4)
(1.0, 4.5708)
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.errors import ParameterError
from ..time._excitation import Excitation, check_level
from ..time.excitations import PointToPoint
from ..time.sampled import Sampled

if TYPE_CHECKING:  # pragma: no cover
    from .shapers import Shaper

__all__ = ["ShapedExcitation", "PiecewiseAcceleration", "acceleration_transform", "support"]

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]


class ShapedExcitation(Excitation):
    """``base`` convolved with ``shaper``: ``x(t) = sum A_i x_base(t - t_i)``."""

    def __init__(self, base: Excitation, shaper: Shaper) -> None:
        from .shapers import Shaper

        if not isinstance(base, Excitation):
            raise ParameterError("excitation", "an Excitation", base)
        if not isinstance(shaper, Shaper):
            raise ParameterError("shaper", "a Shaper", shaper)
        self.base = base
        self.shaper = shaper

    @property
    def continuous_velocity(self) -> bool:  # type: ignore[override]
        """As the base's: delayed copies of a continuous velocity are continuous."""
        return bool(getattr(self.base, "continuous_velocity", False))

    def _pva(self, t: Array) -> tuple[Array, Array, Array]:
        # one call of the base on every delayed time (the integrators call this per step)
        tt = np.asarray(t, dtype=float)
        shifted = (tt[..., None] - self.shaper.times).ravel()
        amps = self.shaper.amplitudes
        p, vel, acc = (q.reshape(*tt.shape, amps.size) @ amps for q in self.base._pva(shifted))
        return p, vel, acc

    def max_frequency(self, level: float = 1e-3) -> float:
        """The base's band (a shaper's gain never exceeds 1)."""
        return self.base.max_frequency(level)

    @property
    def duration(self) -> float:
        """End of the motion, s, from its start (the base's duration plus the shaper's)."""
        a, b = support(self)
        return b - a

    def __repr__(self) -> str:
        return f"ShapedExcitation({self.base!r}, {self.shaper!r})"


class PiecewiseAcceleration(Excitation):
    """A move from rest given by constant accelerations ``accelerations`` (m/s^2) on
    ``len(accelerations)`` equal intervals of ``[t0, t0 + duration]``."""

    continuous_velocity = True

    def __init__(self, accelerations: ArrayLike, duration: float, t0: float = 0.0) -> None:
        a = v.finite_array("accelerations", accelerations)
        if a.ndim != 1 or a.size < 1:
            raise ParameterError("accelerations", "a 1-D array of at least one value")
        self.accelerations = a
        self.duration = v.positive_scalar("duration", duration)
        self.t0 = v.finite_scalar("t0", t0)
        h = self.duration / a.size
        self.h = h
        self._v = np.concatenate(([0.0], np.cumsum(a) * h))
        self._x = np.concatenate(([0.0], np.cumsum(self._v[:-1] * h + a * h * h / 2)))

    @property
    def distance(self) -> float:
        return float(self._x[-1])

    def _pva(self, t: Array) -> tuple[Array, Array, Array]:
        tau = (t - self.t0) / self.h
        n = self.accelerations.size
        j = np.clip(np.floor(tau).astype(int), 0, n - 1)
        inside = (tau >= 0) & (tau < n)
        r = np.clip(t - self.t0, 0.0, self.duration) - j * self.h
        a = np.where(inside, self.accelerations[j], 0.0)
        aj = self.accelerations[j]
        v_end = float(self._v[-1])
        x = self._x[j] + self._v[j] * r + aj * r * r / 2
        x = np.where(tau < 0, 0.0, x + v_end * np.maximum(t - self.t0 - self.duration, 0.0))
        vel = np.where(tau < 0, 0.0, np.where(inside, self._v[j] + aj * r, v_end))
        return x, vel, a

    def max_frequency(self, level: float = 1e-3) -> float:
        """The steps fall as ``1/f``: below ``level`` of the peak above
        ``1 / (pi h level)``."""
        lv = check_level(level)
        return float(1 / (np.pi * self.h * lv))

    def __repr__(self) -> str:
        return (
            f"PiecewiseAcceleration({self.accelerations.size} steps over "
            f"{self.duration:.4g} s, distance {self.distance:.4g} m)"
        )


def support(exc: Excitation) -> tuple[float, float]:
    """``(start, end)``, s, of the cart's acceleration."""
    if isinstance(exc, PointToPoint):
        return exc.t0, exc.t0 + exc.duration
    if isinstance(exc, PiecewiseAcceleration):
        return exc.t0, exc.t0 + exc.duration
    if isinstance(exc, Sampled):
        return float(exc.t[0]), float(exc.t[-1])
    if isinstance(exc, ShapedExcitation):
        a, b = support(exc.base)
        return a, b + exc.shaper.duration
    raise ParameterError(
        "excitation",
        "a PointToPoint, Sampled, PiecewiseAcceleration or shaped move (a finite motion)",
        type(exc).__name__,
    )


def _segments(edges: Array, values: Array, p: CArray) -> CArray:
    """integral of the piecewise-constant ``values`` on ``edges`` times exp(-p t)."""
    e = np.exp(-np.multiply.outer(p, edges))
    return np.asarray(((e[..., :-1] - e[..., 1:]) * values).sum(-1) / p, dtype=complex)


def _linear(t: Array, f: Array, p: CArray) -> CArray:
    """integral of the piecewise-linear interpolant of ``f`` at ``t`` times exp(-p t)."""
    pp = p[..., None]
    h = np.diff(t)
    ea = np.exp(-pp * t[:-1])
    eb = np.exp(-pp * t[1:])
    f0, df = f[:-1], np.diff(f)
    terms = f0 * (ea - eb) / pp + df / h * (-h * eb / pp + (ea - eb) / (pp * pp))
    return np.asarray(terms.sum(-1), dtype=complex)


def acceleration_transform(exc: Excitation, p: ArrayLike) -> CArray:
    """``integral a(t) exp(-p t) dt`` of the cart's acceleration at the complex ``p``
    (nonzero, any shape), exact for the finite moves of :func:`support`."""
    pa = np.asarray(p, dtype=complex)
    if np.any(pa == 0):
        raise ParameterError("p", "nonzero complex frequencies", 0)
    if isinstance(exc, ShapedExcitation):
        s = exc.shaper
        gain = np.exp(-np.multiply.outer(pa, s.times)) @ s.amplitudes
        return np.asarray(acceleration_transform(exc.base, pa) * gain, dtype=complex)
    if isinstance(exc, PointToPoint):
        ta, tc, _ = exc.profile
        edges = exc.t0 + np.array([0.0, ta, ta + tc, 2 * ta + tc])
        return _segments(edges, np.array([exc.a_max, 0.0, -exc.a_max]), pa)
    if isinstance(exc, PiecewiseAcceleration):
        edges = exc.t0 + np.arange(exc.accelerations.size + 1, dtype=float) * exc.h
        return _segments(edges, exc.accelerations, pa)
    if isinstance(exc, Sampled):
        acc = exc._acc if exc.kind == "acceleration" else exc._spline(exc.t, 2)
        return _linear(exc.t, np.asarray(acc, dtype=float), pa)
    support(exc)  # raises with the list of supported motions
    raise AssertionError  # pragma: no cover
