"""Spherical chains in 3D: a gantry cart moving in x and y, each link on a 2-DOF spherical
joint, the full nonlinear dynamics in O(n) per step (:mod:`pendula.time._spherical_jit`).

Coordinates: absolute Cardan angles per link, ``e = (-sin a cos b, -sin b, -cos a cos b)``
(z up). They are chosen over unit vectors because the hanging state is regular in them,
``b = 0`` is exactly pendula's planar chain with ``phi = a`` (and ``a = 0`` the planar chain
in y with ``phi = b``), the linearisation is two planar models, and an ODE integrator needs
no constraint projection. Their one singularity, ``cos b = 0`` (a link horizontal along
y), is a coordinate singularity only (the kernel works with the links' directions): a run
that reaches ``|cos b| < 1e-6`` is stopped with an error.

Model: each link and bob is one body symmetric about the link; the ball joints transmit no
torque about the link's axis, so each body's spin about its own axis is conserved and
decoupled, and taken zero (the bob's inertia about the link's axis never enters).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.errors import ParameterError
from ..model.damping import Damping
from ._integrate import RK4_LIMIT
from .bodies import RigidBodies
from .excitations import Excitation, as_excitation
from .spherical_result import SphericalSimulation

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["SphericalSimulation", "simulate_spherical", "spherical_kernels"]

Array = NDArray[np.float64]

#: Smallest ``|cos beta|`` an adaptive run accepts (the angles' singularity).
SINGULAR = 1e-6
#: Most link-revolutions (links x the revolutions the fastest initial rate makes over the
#: run) an adaptive run takes on. DOP853 at rtol 1e-9 takes about 30 (one link) to 400
#: (six coupled links) evaluations per revolution (measured), each O(n): at this bound a
#: run is about 1e6 evaluations, a minute or two.
MAX_REVOLUTIONS = 2e4


def check_rates(n: int, span: float, dalpha: Array, dbeta: Array) -> None:
    """Refuse initial rates that would keep the adaptive integrator busy for hours."""
    top_a = float(np.abs(dalpha).max(initial=0.0))
    top_b = float(np.abs(dbeta).max(initial=0.0))
    rate = max(top_a, top_b)
    work = n * rate * span / (2 * np.pi)
    if work > MAX_REVOLUTIONS:
        name = "dalpha0" if top_a >= top_b else "dbeta0"
        raise ParameterError(
            name, f"rates whose revolutions over the run, times the links, stay <= "
            f"{MAX_REVOLUTIONS:.0e} (got {rate:.3g} rad/s over {span:.3g} s, "
            f"{work:.3g} link-revolutions; the adaptive integrator takes hundreds of steps "
            "per revolution); give smaller rates or a shorter run",
        )  # fmt: skip


def spherical_kernels() -> Any:
    """The compiled kernels (module :mod:`._spherical_jit`, imported on first use)."""
    from . import _spherical_jit

    return _spherical_jit


def simulate_spherical(
    chain: Chain,
    t: ArrayLike,
    excitation_x: Excitation | None = None,
    excitation_y: Excitation | None = None,
    bodies: RigidBodies | None = None,
    damping: Damping | dict[str, Any] | None = None,
    alpha0: ArrayLike | float = 0.0,
    beta0: ArrayLike | float = 0.0,
    dalpha0: ArrayLike | float = 0.0,
    dbeta0: ArrayLike | float = 0.0,
    method: str = "dop853",
    rtol: float = 1e-9,
    atol: float = 1e-12,
    substeps: int | None = None,
) -> SphericalSimulation:
    """Simulate ``chain`` swinging in 3D under a cart moving in x and y.

    Parameters
    ----------
    chain : Chain
        Masses, lengths, payload and g (rigid-body fields when it has them).
    t : array_like
        Uniformly spaced output times, s.
    excitation_x, excitation_y : Excitation, optional
        The cart's motion along x and along y (any pendula excitation; default at rest).
    bodies : RigidBodies, optional
        Link masses, centres, inertias and bob inertias (default: the chain's, or point
        masses).
    damping : Damping, optional
        Joint dampers (on the links' relative angular velocities) and drag (horizontal, on
        each bob's absolute velocity).
    alpha0, beta0, dalpha0, dbeta0 : float or array_like
        Initial angles (rad) and rates (rad/s), one value or one per link.
    method : {"dop853", "rk4"}
        Adaptive DOP853 (``rtol``, ``atol``) or fixed-step RK4 (``substeps`` per output).

    Examples
    --------
    >>> import numpy as np
    >>> from pendula import Chain, Harmonic
    >>> c = Chain.uniform(3, mass=0.2, length=0.3, payload=1.0)
    >>> sim = simulate_spherical(c, np.linspace(0, 1, 51), alpha0=0.2, dbeta0=1.0, rtol=1e-11)
    >>> sim.positions.shape, bool(sim.energy_drift() < 1e-7)
    ((51, 3, 3), True)
    """
    from .rigid import dop853, rigid_setup
    from .simulate import _grid, _initial, _memory

    n = chain.n
    tt = _grid(t, 2 * n)
    st = rigid_setup(chain, bodies, damping, method, rtol, atol, substeps)
    b = st.bodies
    ex, ey = as_excitation(excitation_x), as_excitation(excitation_y)
    mu, ms, inertia, c, cd = st.mu, st.ms, st.inertia, st.joints, st.drag
    y0 = np.concatenate((_initial("alpha0", alpha0, n), _initial("beta0", beta0, n)))
    v0 = np.concatenate((_initial("dalpha0", dalpha0, n), _initial("dbeta0", dbeta0, n)))
    if np.any(np.abs(np.cos(y0[n:])) < SINGULAR):
        raise ParameterError("beta0", "away from +-pi/2 (the angles' singularity)", beta0)
    k = spherical_kernels()
    ell, g = chain.lengths, chain.g
    info: dict[str, Any] = {}
    if method == "dop853":
        check_rates(n, float(tt[-1] - tt[0]), v0[:n], v0[n:])

        def f(time: float, y: Array) -> Array:
            tv = np.array([time])
            _, xd, xdd = ex._pva(tv)
            _, yd, ydd = ey._pva(tv)
            aa, ab = k.rhs_alloc(y[:n], y[n : 2 * n], y[2 * n : 3 * n], y[3 * n :], xdd[0],
                                 ydd[0], xd[0], yd[0], mu, ms, inertia, ell, g, c, cd)  # fmt: skip
            out = np.concatenate((y[2 * n :], aa, ab))
            if not np.isfinite(out).all() or np.any(np.abs(np.cos(y[n : 2 * n])) < SINGULAR):
                raise ParameterError(
                    "alpha0/beta0",
                    "a motion that keeps every link off the angles' singularity (cos b = 0)",
                    detail=f"reached at t={time:.6g} s",
                )
            return out

        sol = dop853(f, tt, np.concatenate((y0, v0)), st.rtol, st.atol)
        ys, vs = sol.y[: 2 * n].T.copy(), sol.y[2 * n :].T.copy()
        info["nfev"] = int(sol.nfev)
    else:
        sub = st.substeps
        _memory(8.0 * tt.size * (8 * n + 8 + 8 * sub), "simulate_spherical (rk4)", "fewer samples")
        ys, vs = _rk4(tt, ex, ey, mu, ms, inertia, ell, g, c, cd, y0, v0, sub)
        info["substeps"] = sub
    px, vx, ax = ex._pva(tt)
    py, vy, ay = ey._pva(tt)
    return SphericalSimulation(
        t=tt,
        alpha=ys[:, :n],
        beta=ys[:, n:],
        alpha_rates=vs[:, :n],
        beta_rates=vs[:, n:],
        cart_position=np.stack((px, py), axis=1),
        cart_velocity=np.stack((vx, vy), axis=1),
        cart_acceleration=np.stack((ax, ay), axis=1),
        lengths=chain.lengths,
        point_masses=chain.point_masses,
        bodies=b,
        g=g,
        method=method,
        info=info,
    )


def _rk4(
    tt: Array,
    ex: Excitation,
    ey: Excitation,
    mu: Array,
    ms: Array,
    inertia: Array,
    ell: Array,
    g: float,
    c: Array,
    cd: Array,
    y0: Array,
    v0: Array,
    sub: int,
) -> tuple[Array, Array]:
    from .rigid import rk4_failed, rk4_grid, top_frequency_rigid

    w_top = top_frequency_rigid(mu, ms, inertia, ell, g)  # the planar model's, both axes
    h, fine, remedy = rk4_grid(tt, sub, w_top)
    _, velx, accx = ex._pva(fine)
    _, vely, accy = ey._pva(fine)
    acc = np.ascontiguousarray(np.stack((accx, accy), axis=1))
    vel = np.ascontiguousarray(np.stack((velx, vely), axis=1))
    rest = g * np.cumsum(mu[::-1])[::-1]
    ys, vs, status, step, w = spherical_kernels().rk4(
        y0, v0, acc, vel, h, sub, tt.size, mu, ms, inertia, ell, g, c, cd, rest, w_top, RK4_LIMIT
    )
    rk4_failed(status, tt, step, h, w, sub, remedy)
    return ys, vs
