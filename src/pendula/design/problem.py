"""The optimisation problem of one design form at one number of links (internal).

Variables ``z = (log masses, log lengths)`` of the free parameters (every link for a graded
chain, the cell's for a periodic one) and the epigraph variable ``t`` (dB): minimise ``t``
subject to ``t >= L(w_f)`` at every frequency of the spec's grid, the total length and
mass, and the gap edges (the highest mode below the band and the lowest above it stay
outside it, widened by the spec's margin; eigenvalue derivatives of the beaded string).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.linalg import eigh_tridiagonal

from .gradients import string_levels
from .spec import DesignSpec

__all__ = ["Problem", "string_eigen", "modes_rad_s"]

Arr = NDArray[Any]


def _springs(m: Arr, ell: Arr, payload: float, g: float) -> tuple[Arr, Arr]:
    mb = np.array(m, dtype=float)
    mb[..., -1] += payload
    S = np.cumsum(mb[..., ::-1], axis=-1)[..., ::-1]
    return g * S / ell, mb


def modes_rad_s(m: Arr, ell: Arr, payload: float, g: float) -> Arr:
    """Natural frequencies (rad/s) of one chain from the symmetric string matrix."""
    k, mb = _springs(m, ell, payload, g)
    kn = np.append(k[1:], 0.0)
    d = (k + kn) / mb
    e = -k[1:] / np.sqrt(mb[:-1] * mb[1:])
    lam = eigh_tridiagonal(d, e, eigvals_only=True)
    return np.sqrt(np.maximum(lam, 0.0))


def string_eigen(m: Arr, ell: Arr, payload: float, g: float, index: int) -> tuple[float, Arr, Arr]:
    """Eigenvalue ``index`` (0-based, ascending) of the string, ``lambda = omega^2``, and
    its derivatives with respect to the masses and the lengths."""
    k, mb = _springs(m, ell, payload, g)
    kn = np.append(k[1:], 0.0)
    d = (k + kn) / mb
    e = -k[1:] / np.sqrt(mb[:-1] * mb[1:])
    lam, y = eigh_tridiagonal(d, e, select="i", select_range=(index, index))
    lam0 = float(lam[0])
    vv = y[:, 0] / np.sqrt(mb)  # v^T M v = 1
    dv = np.diff(np.concatenate(([0.0], vv)))  # fixed at the cart
    gk = dv**2  # d lambda / d k_j
    dm = -lam0 * vv**2 + np.cumsum(gk * g / ell)
    dl = -gk * k / ell
    return lam0, dm, dl


@dataclass
class Problem:
    """One form (graded or periodic with ``cell`` links) at ``n`` links."""

    spec: DesignSpec
    n: int
    cell: int | None  # None: graded
    omegas: Arr = field(init=False)
    P: Arr = field(init=False)
    joints: Arr = field(init=False)
    drag: Arr = field(init=False)
    beta: float = field(init=False)
    q: int = field(init=False)
    evaluations: int = field(default=0, init=False)

    def __post_init__(self) -> None:
        n = self.n
        p = n if self.cell is None else self.cell
        self.P = np.zeros((n, p))
        self.P[np.arange(n), np.arange(n) % p] = 1.0
        self.omegas = self.spec.grid()
        d = self.spec.damping_for(n)
        self.joints = d.joint_coefficients(n)
        self.drag = d.drag_coefficients(n)
        self.beta = float(d.beta)
        self.q = self.spec.mass_index(n)

    @property
    def nfree(self) -> int:
        return int(self.P.shape[1])

    def unpack(self, z: Arr) -> tuple[Arr, Arr]:
        p = self.nfree
        return self.P @ np.exp(z[:p]), self.P @ np.exp(z[p : 2 * p])

    def pack(self, masses: Arr, lengths: Arr) -> Arr:
        """Free variables of a chain of this form (the first cell for periodic)."""
        p = self.nfree
        return np.log(np.concatenate((np.asarray(masses)[:p], np.asarray(lengths)[:p])))

    def bounds(self) -> list[tuple[float, float]]:
        s = self.spec
        p = self.nfree
        mb = [(np.log(s.mass_bounds[0]), np.log(s.mass_bounds[1]))] * p
        lb = [(np.log(s.length_bounds[0]), np.log(s.length_bounds[1]))] * p
        return mb + lb + [(-1e4, 1e4)]

    # ------------------------------------------------------------------ evaluations
    def levels(self, z: Arr, gradient: bool = True) -> tuple[Arr, Arr | None]:
        """Levels (dB) on the grid and their Jacobian with respect to ``z``."""
        m, ell = self.unpack(z)
        self.evaluations += 1
        s = self.spec
        lev, gm, gl = string_levels(
            m[None], ell[None], s.payload, s.g, self.omegas, self.joints, self.drag,
            beta=self.beta, mass=self.q, gradient=gradient,
        )  # fmt: skip
        if not gradient:
            return lev[0], None
        assert gm is not None and gl is not None
        J = np.concatenate(((gm[0] * m) @ self.P, (gl[0] * ell) @ self.P), axis=1)
        return lev[0], J

    def batch_levels(self, masses: Arr, lengths: Arr) -> Arr:
        """Levels (B, F) of a batch of chains (no gradients)."""
        s = self.spec
        lev, _, _ = string_levels(
            masses, lengths, s.payload, s.g, self.omegas, self.joints, self.drag,
            beta=self.beta, mass=self.q, gradient=False,
        )  # fmt: skip
        return lev

    def gap_index(self, z: Arr) -> int:
        """Number of modes below the band's geometric centre."""
        m, ell = self.unpack(z)
        w = modes_rad_s(m, ell, self.spec.payload, self.spec.g)
        lo, hi = self.spec.band_rad_s
        return int(np.sum(w < np.sqrt(lo * hi)))

    def constraints(self, k_below: int, analytic: bool = True) -> list[dict[str, Any]]:
        """SLSQP constraints (each ``fun(x) >= 0``); ``k_below`` modes kept below the band."""
        s = self.spec
        p = self.nfree
        cnt = self.P.sum(axis=0)
        lo, hi = self.spec.guard_rad_s  # the band widened by the spec's margin
        out: list[dict[str, Any]] = []

        def levels_fun(x: Arr) -> Arr:
            return x[-1] - self.levels(x[:-1], gradient=False)[0]

        def levels_jac(x: Arr) -> Arr:
            _, J = self.levels(x[:-1])
            assert J is not None
            return np.hstack((-J, np.ones((J.shape[0], 1))))

        out.append({"type": "ineq", "fun": levels_fun, **({"jac": levels_jac} if analytic else {})})

        def length_fun(x: Arr) -> float:
            return float(1.0 - cnt @ np.exp(x[p : 2 * p]) / s.total_length)

        def length_jac(x: Arr) -> Arr:
            j = np.zeros(x.size)
            j[p : 2 * p] = -cnt * np.exp(x[p : 2 * p]) / s.total_length
            return j

        out.append({"type": "ineq", "fun": length_fun, **({"jac": length_jac} if analytic else {})})
        if s.total_mass is not None:
            tm = float(s.total_mass)

            def mass_fun(x: Arr) -> float:
                return float(1.0 - (cnt @ np.exp(x[:p]) + s.payload) / tm)

            def mass_jac(x: Arr) -> Arr:
                j = np.zeros(x.size)
                j[:p] = -cnt * np.exp(x[:p]) / tm
                return j

            out.append({"type": "ineq", "fun": mass_fun, **({"jac": mass_jac} if analytic else {})})
        out += self._gap_constraints(k_below, lo, hi, 0.0, analytic)
        return out

    def margin_constraints(self, k_below: int, required_db: float) -> list[dict[str, Any]]:
        """SLSQP constraints of the margin objective, ``x = (z, u)`` with ``u = log(1 + m)``:
        the levels on the grid at most ``required_db``, the totals, and the modes around
        the band outside ``low e^-u .. high e^u``."""
        s = self.spec
        lo, hi = s.band_rad_s
        base = self.constraints(k_below, analytic=True)

        def levels_fun(x: Arr) -> Arr:
            return required_db - self.levels(x[:-1], gradient=False)[0]

        def levels_jac(x: Arr) -> Arr:
            _, J = self.levels(x[:-1])
            assert J is not None
            return np.hstack((-J, np.zeros((J.shape[0], 1))))

        out: list[dict[str, Any]] = [{"type": "ineq", "fun": levels_fun, "jac": levels_jac}]
        out += base[1 : 3 if s.total_mass is not None else 2]  # the totals: u not in them
        out += self._gap_constraints(k_below, lo, hi, -2.0, True)
        return out

    def _gap_constraints(
        self, k_below: int, lo: float, hi: float, shift: float, analytic: bool
    ) -> list[dict[str, Any]]:
        """The highest mode below the band at most ``lo`` and the lowest above at least
        ``hi``, in log frequency squared, plus ``shift * x[-1]`` (0, or -2 for the margin
        objective's ``u``: the edges move out to ``lo e^-u``, ``hi e^u``)."""
        s = self.spec
        p = self.nfree
        out: list[dict[str, Any]] = []
        for index, sign, edge in ((k_below - 1, -1.0, lo), (k_below, 1.0, hi)):
            if not 0 <= index < self.n:
                continue

            def gap_fun(
                x: Arr, index: int = index, sign: float = sign, edge: float = edge
            ) -> float:
                m, ell = self.unpack(x[:-1])
                lam, _, _ = string_eigen(m, ell, s.payload, s.g, index)
                val = sign * (np.log(max(lam, 1e-300)) - 2 * np.log(edge)) + shift * x[-1]
                return float(val)

            def gap_jac(x: Arr, index: int = index, sign: float = sign) -> Arr:
                m, ell = self.unpack(x[:-1])
                lam, dm, dl = string_eigen(m, ell, s.payload, s.g, index)
                j = np.zeros(x.size)
                j[:p] = sign * (dm * m) @ self.P / lam
                j[p : 2 * p] = sign * (dl * ell) @ self.P / lam
                j[-1] = shift
                return j

            out.append({"type": "ineq", "fun": gap_fun, **({"jac": gap_jac} if analytic else {})})
        return out
