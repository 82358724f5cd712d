"""A user's sampled cart motion (from arrays or a CSV file)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.errors import ParameterError
from ._excitation import Excitation, check_level

__all__ = ["Sampled"]

Array = NDArray[np.float64]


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

        One header line is allowed; blank lines and lines starting with ``#`` are skipped.
        Every other row must hold finite numbers: a NaN, an empty field or text raises
        ParameterError naming the file and line (rows are never dropped silently)."""
        _, data = v.numeric_csv("path", path, min_columns=2, min_rows=4)
        return cls(data[:, 0], data[:, 1], kind=kind)

    def max_frequency(self, level: float = 1e-3) -> float:
        """The Nyquist frequency of the samples, ``1 / (2 min dt)``: the interpolant holds
        nothing the samples resolve above it (its kinks add a tail falling as ``1/f^2``)."""
        check_level(level)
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
