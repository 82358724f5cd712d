"""Extra-insensitive (EI) shaper designs (internal).

Undamped: the closed forms (Singhose, Seering & Singer 1994). One hump: ``(1+V)/4,
(1-V)/2, (1+V)/4`` at ``0, T/2, T``; two humps: ``A1, 1/2 - A1, 1/2 - A1, A1`` at
``0, T/2, T, 3T/2`` with ``A1 = (3X^2 + 2X + 3V^2) / (16 X)``,
``X = (V^2 (sqrt(1 - V^2) + 1))^(1/3)``.

Damped: the defining conditions solved from the undamped start. One hump: V = tol with
dV/domega = 0 at the design frequency, V = 0 at one frequency below and one above (6
equations, 6 unknowns). Two humps: V = 0 at the design frequency, V = tol with
dV/domega = 0 at one hump below and one above, impulses equally spaced (6 equations, 6
unknowns: three amplitudes, the spacing, the two hump frequencies).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..core.errors import ParameterError

__all__ = ["ei_design", "vib"]

Array = NDArray[np.float64]


def vib(t: Array, a: Array, w: float, z: float) -> complex:
    """``sum A_i exp((zeta w + i w_d) t_i) exp(-zeta w t_N)``: its modulus is V."""
    wd = w * np.sqrt(1 - z * z)
    return complex(np.sum(a * np.exp((z * w) * (t - t[-1]) + 1j * wd * t)))


def _dv(t: Array, a: Array, w: float, z: float) -> float:
    h = 1e-6 * w
    return (abs(vib(t, a, w + h, z)) - abs(vib(t, a, w - h, z))) / (2 * h) * w


def _closed(tol: float, humps: int) -> tuple[Array, Array]:
    if humps == 1:
        return np.array([0.0, 0.5, 1.0]), np.array([(1 + tol) / 4, (1 - tol) / 2, (1 + tol) / 4])
    x = (tol * tol * (np.sqrt(1 - tol * tol) + 1)) ** (1 / 3)
    a1 = (3 * x * x + 2 * x + 3 * tol * tol) / (16 * x)
    return np.array([0.0, 0.5, 1.0, 1.5]), np.array([a1, 0.5 - a1, 0.5 - a1, a1])


def ei_design(w: float, z: float, tol: float, humps: int) -> tuple[Array, Array]:
    """Impulse times (s) and amplitudes of the EI shaper."""
    from scipy.optimize import least_squares

    tn, a0 = _closed(tol, humps)
    period = 2 * np.pi / w
    if z == 0:
        return tn * period, a0
    wd = w * np.sqrt(1 - z * z)
    t0 = tn * 2 * np.pi / wd
    if humps == 1:
        r = np.arccos(-(1 - tol) / (1 + tol)) / np.pi
        x0 = np.array([a0[0], a0[2], t0[1], t0[2], r * w, (2 - r) * w])

        def res(x: Array) -> Array:
            a = np.array([x[0], 1 - x[0] - x[1], x[1]])
            t = np.array([0.0, x[2], x[3]])
            lo, hi = vib(t, a, x[4], z), vib(t, a, x[5], z)
            return np.array(
                [
                    abs(vib(t, a, w, z)) - tol,
                    _dv(t, a, w, z),
                    lo.real,
                    lo.imag,
                    hi.real,
                    hi.imag,
                ]
            )

        sol = least_squares(res, x0, xtol=1e-15, ftol=1e-15, gtol=1e-15)
        x = sol.x
        a, t = np.array([x[0], 1 - x[0] - x[1], x[1]]), np.array([0.0, x[2], x[3]])
    else:
        # hump positions of the undamped design (maxima of V on each side)
        rr = np.linspace(0.75, 1.25, 4001)
        vv = np.abs(np.exp(1j * 2 * np.pi * rr[:, None] * tn[None, :]) @ a0)
        lo_i = int(np.argmax(np.where(rr < 1, vv, -1)))
        hi_i = int(np.argmax(np.where(rr > 1, vv, -1)))
        # equally spaced impulses (as undamped): amplitudes, spacing and the two humps
        x0 = np.array([a0[0], a0[1], a0[2], t0[1], rr[lo_i] * w, rr[hi_i] * w])

        def res(x: Array) -> Array:
            a = np.array([x[0], x[1], x[2], 1 - x[0] - x[1] - x[2]])
            t = np.arange(4) * x[3]
            d = vib(t, a, w, z)
            return np.array(
                [
                    d.real,
                    d.imag,
                    abs(vib(t, a, x[4], z)) - tol,
                    _dv(t, a, x[4], z),
                    abs(vib(t, a, x[5], z)) - tol,
                    _dv(t, a, x[5], z),
                ]
            )

        lo = np.array([0, 0, 0, 0, 0.7 * w, w * (1 + 1e-3)])
        hi = np.array([1, 1, 1, np.inf, w * (1 - 1e-3), 1.3 * w])
        sol = least_squares(res, x0, bounds=(lo, hi), xtol=1e-15, ftol=1e-15, gtol=1e-15)
        x = sol.x
        a = np.array([x[0], x[1], x[2], 1 - x[0] - x[1] - x[2]])
        t = np.arange(4) * x[3]
    if not (np.all(np.diff(t) > 0) and np.all(a > 0) and np.max(np.abs(sol.fun)) < 1e-8):
        raise ParameterError(
            "zeta", "a damping ratio for which the EI conditions have a solution", z
        )
    return t, a
