"""The adaptive (DOP853) and fixed-step (RK4) integrators of :func:`pendula.simulate`
(internal).

Linear, in the angles: ``phi'' = e_1 x''/l_1 - M^-1 (K phi + C phi') + L^-1 (c/m (x' - u'))``
with tridiagonal products only (``M^-1 L^T = L^-1 m^-1`` because ``M = L^T m L``, ``u = L
phi``); the last term is the drag on each mass's absolute horizontal velocity
``X' = x' - u'``. Nonlinear: the rod-tension kernels of :mod:`._nonlinear_jit`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..core.errors import ParameterError
from ..model.damping import Damping
from .excitations import Excitation

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["ivp", "rk4", "RK4_LIMIT"]

Array = NDArray[np.float64]

#: Largest ``h * omega`` RK4 accepts (its stability limit on the imaginary axis is 2.83).
RK4_LIMIT = 2.5


def _tri(dg: Array, lw: Array, upp: Array, x: Array) -> Array:
    out = dg * x
    out[1:] += lw * x[:-1]
    out[:-1] += upp * x[1:]
    return out


def ivp(
    chain: Chain,
    t: Array,
    exc: Excitation,
    d: Damping,
    phi0: Array,
    dphi0: Array,
    nonlinear: bool,
    rtol: float,
    atol: float,
) -> tuple[Array, Array, dict[str, Any]]:
    """DOP853 (scipy's ``solve_ivp``) on the first-order system; ``t_eval = t``."""
    from scipy.integrate import solve_ivp

    n = chain.n
    m, ell, g = chain.point_masses, chain.lengths, chain.g
    c = d.joint_coefficients(n) if d.has_joints else np.zeros(n)
    cd = d.drag_coefficients(n) if d.has_drag else np.zeros(n)
    drag = d.has_drag

    def cart(tt: float) -> tuple[float, float]:
        _, xd, xdd = exc._pva(np.array([tt]))
        return float(xd[0]), float(xdd[0])

    if nonlinear:
        from ._nonlinear import kernels

        rhs = kernels()["rhs_alloc"]

        def f(tt: float, y: Array) -> Array:
            xd, xdd = cart(tt)
            out = np.concatenate((y[n:], rhs(y[:n], y[n:], xdd, xd, m, ell, g, c, cd)))
            if not np.isfinite(out).all():
                raise ParameterError(
                    "phi0/dphi0",
                    "a motion the integrator can follow",
                    detail=f"not finite at t={tt:.6g} s",
                )
            return out
    else:
        lin = chain.linear()
        lo, di, up = lin.system_tridiagonal()
        cj, co = d.phi_damping_tridiagonal(chain)
        md, mo = lin.minv_diagonal, lin.minv_offdiagonal
        cdm = cd / m

        def f(tt: float, y: Array) -> Array:
            phi, dphi = y[:n], y[n:]
            xd, xdd = cart(tt)
            acc = -_tri(di, lo, up, phi) - d.alpha * dphi - d.beta * _tri(di, lo, up, dphi)
            if d.has_joints:
                acc -= _tri(md, mo, mo, _tri(cj, co, co, dphi))
            if drag:
                w = cdm * (xd - np.cumsum(ell * dphi))  # drag force / m on X' = x' - u'
                acc += np.diff(w, prepend=0.0) / ell  # L^-1 w
            acc[0] += xdd / ell[0]
            return np.concatenate((dphi, acc))

    sol = solve_ivp(
        f,
        (t[0], t[-1]),
        np.concatenate((phi0, dphi0)),
        method="DOP853",
        t_eval=t,
        rtol=rtol,
        atol=atol,
    )
    if not sol.success:
        raise ParameterError(
            "t", "a span the integrator can cover", detail=f"DOP853 stopped: {sol.message}"
        )
    return sol.y[:n].T.copy(), sol.y[n:].T.copy(), {"nfev": int(sol.nfev)}


def rk4(
    chain: Chain,
    t: Array,
    exc: Excitation,
    d: Damping,
    phi0: Array,
    dphi0: Array,
    substeps: int,
    w_top: float,
) -> tuple[Array, Array]:
    """Fixed-step RK4 of the nonlinear equations, ``substeps`` steps per output interval.

    Refused before the run when ``h w_top > RK4_LIMIT`` (at rest); stopped during the run
    when ``h`` exceeds it for the *current* frequencies (the at-rest top frequency scaled
    by ``sqrt(max T_i / (g S_i))`` over the rod tensions, plus the largest spin rate) or when
    the state stops being finite."""
    from ._nonlinear import kernels

    dt = float(t[1] - t[0])
    h = dt / substeps
    remedy = 'more substeps (>= {}), or method="dop853" (adaptive)'
    if h * w_top > RK4_LIMIT:
        need = int(np.ceil(dt * w_top / RK4_LIMIT))
        raise ParameterError(
            "t spacing / substeps",
            f"<= {RK4_LIMIT / w_top:.3g} s to resolve the highest natural frequency "
            f"({w_top:.4g} rad/s) with RK4",
            h,
            detail=remedy.format(need),
        )
    fine = t[0] + h / 2 * np.arange(2 * substeps * (t.size - 1) + 1)
    _, vel, acc = exc._pva(fine)
    n = chain.n
    c = d.joint_coefficients(n) if d.has_joints else np.zeros(n)
    cd = d.drag_coefficients(n) if d.has_drag else np.zeros(n)
    rest = chain.g * chain.hanging_masses
    phi, dphi, status, step, w = kernels()["rk4"](
        phi0,
        dphi0,
        acc,
        vel,
        h,
        substeps,
        t.size,
        chain.point_masses,
        chain.lengths,
        chain.g,
        c,
        cd,
        rest,
        w_top,
        RK4_LIMIT,
    )
    if status:
        when = float(t[0] + step * h)
        if status == 1:
            need = int(np.ceil(dt * w / RK4_LIMIT))
            raise ParameterError(
                "substeps",
                f"enough for the motion's current frequencies (h w <= {RK4_LIMIT})",
                substeps,
                detail=f"at t={when:.6g} s the chain moves at about {w:.4g} rad/s, so a step "
                f"of {h:.3g} s is unstable; use " + remedy.format(need),
            )
        raise ParameterError(
            "substeps",
            "small enough to keep the RK4 solution finite",
            substeps,
            detail=f"the state is not finite at t={when:.6g} s; use " + remedy.format(2 * substeps),
        )
    return phi, dphi
