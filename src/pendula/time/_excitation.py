"""The base class of cart excitations and the checks their parameters share (internal)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.errors import ParameterError

__all__ = ["Excitation", "finite", "positive", "check_level", "store"]

Array = NDArray[np.float64]


def finite(name: str, value: Any) -> float:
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


def positive(name: str, value: Any) -> float:
    if isinstance(value, bool):
        raise ParameterError(name, "a finite number > 0", value)
    return v.positive_scalar(name, value)


def check_level(level: Any) -> float:
    lv = finite("level", level)
    if not 0 < lv < 1:
        raise ParameterError("level", "in (0, 1) (a fraction of the spectrum's peak)", level)
    return lv


def store(obj: Any, name: str, value: float) -> None:
    object.__setattr__(obj, name, value)


class Excitation:
    """Base class: a cart motion ``x(t)``. Subclasses define :meth:`_pva` and
    :meth:`max_frequency` (the base class's is ``inf``: an unknown band).

    ``continuous_velocity`` (class attribute, default False) says that the cart's velocity
    is continuous at every time, its acceleration only having jumps (a move from rest): the
    linear integrator then takes the acceleration's mean over each step, which keeps a jump
    between steps second order. A motion cut off at its ends (a sweep, a record) has jumps
    of the velocity there, which that mean would turn into impulses; it is sampled."""

    continuous_velocity: bool = False

    def _pva(self, t: Array) -> tuple[Array, Array, Array]:  # pragma: no cover - abstract
        raise NotImplementedError

    def max_frequency(self, level: float = 1e-3) -> float:
        """Frequency, Hz, above which the cart acceleration's spectrum stays below ``level``
        times its peak (``inf`` when unknown)."""
        check_level(level)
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
