"""Planar nonlinear simulation of rigid-body chains (links with mass and inertia, bobs with
rotary inertia) in O(n) per step: the articulated-body recursion of
:mod:`pendula.time._rigid_jit`, integrated with DOP853 (adaptive) or RK4 (fixed step).

:func:`pendula.simulate` uses it for ``nonlinear=True`` when the chain has rigid-body
fields; point-mass chains keep the rod-tension kernels bit for bit. With zero link mass and
inertia the two agree to round-off (tested to 1e-14 at the right-hand side).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.errors import ParameterError
from ..model.damping import Damping, as_damping
from ._integrate import RK4_LIMIT
from .bodies import RigidBodies, body_constants
from .excitations import Excitation, as_excitation
from .simulation import Simulation

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["RigidSimulation", "simulate_rigid", "rigid_kernels", "top_frequency_rigid"]

Array = NDArray[np.float64]


def rigid_kernels() -> Any:
    """The compiled planar kernels (module :mod:`._rigid_jit`, imported on first use)."""
    from . import _rigid_jit

    return _rigid_jit


def top_frequency_rigid(mu: Array, ms: Array, inertia: Array, ell: Array, g: float) -> float:
    """Estimate of the highest natural frequency at rest, rad/s: power iteration on the
    linearised dynamics ``-M^-1 K`` applied by the O(n) kernel (an odd function of the
    angles at rest, so a small amplitude is linear to ~1e-12), times 1.05."""
    k = rigid_kernels()
    n = ell.size
    x = np.where(np.arange(n) % 2 == 0, 1.0, -1.0) * (1.0 + 0.1 * np.cos(np.arange(n)))
    zero = np.zeros(n)
    lam = 0.0
    eps = 1e-7
    for _ in range(60 if n > 1 else 1):
        x /= np.max(np.abs(x))
        y = -k.rhs_alloc(eps * x, zero, 0.0, 0.0, mu, ms, inertia, ell, g, zero, zero) / eps
        lam = float(np.dot(x, y) / np.dot(x, x)) if n > 1 else float(y[0] / x[0])
        x = y
    return 1.05 * float(np.sqrt(max(lam, 0.0)))


@dataclass(frozen=True)
class Setup:
    """The checked inputs shared by :func:`simulate_rigid` and
    :func:`pendula.time.spherical.simulate_spherical`."""

    bodies: RigidBodies
    substeps: int
    rtol: float
    atol: float
    joints: Array
    drag: Array
    mu: Array
    ms: Array
    inertia: Array


def rigid_setup(
    chain: Chain, bodies: RigidBodies | None, damping: Damping | dict[str, Any] | None,
    method: str, rtol: float, atol: float, substeps: int | None,
) -> Setup:  # fmt: skip
    """Check the bodies, method, tolerances, substeps and damping (joint dampers and drag
    only) of a rigid-body run; the dampers' coefficients and the bodies' constants."""
    from .simulate import _tolerance

    n = chain.n
    b = RigidBodies.from_chain(chain) if bodies is None else bodies
    if not isinstance(b, RigidBodies) or b.n != n:
        raise ParameterError("bodies", f"RigidBodies for {n} links", bodies)
    if method not in ("dop853", "rk4"):
        raise ParameterError("method", "'dop853' or 'rk4'", method)
    sub = 1 if substeps is None else v.positive_int("substeps", substeps)
    rt = _tolerance("rtol", rtol, 1e-13, 0.1)
    at = _tolerance("atol", atol, 1e-300, 1.0)
    d = as_damping(damping)
    if d.zeta > 0 or d.alpha or d.beta:
        raise ParameterError("damping", "joint dampers and drag only for nonlinear runs")
    c = d.joint_coefficients(n) if d.has_joints else np.zeros(n)
    cd = d.drag_coefficients(n) if d.has_drag else np.zeros(n)
    mu, ms, inertia = body_constants(b, chain.point_masses, chain.lengths)
    return Setup(b, sub, rt, at, c, cd, mu, ms, inertia)


def dop853(f: Callable[[float, Array], Array], tt: Array, y0: Array, rt: float, at: float) -> Any:
    """``solve_ivp(f, ...)`` with DOP853 at the outputs ``tt``; a failure is a ParameterError."""
    from scipy.integrate import solve_ivp

    sol = solve_ivp(f, (tt[0], tt[-1]), y0, method="DOP853", t_eval=tt, rtol=rt, atol=at)
    if not sol.success:  # pragma: no cover - DOP853 fails only on non-finite states
        raise ParameterError("t", "a span the integrator can cover", detail=sol.message)
    return sol


def rk4_grid(tt: Array, sub: int, w_top: float) -> tuple[float, Array, str]:
    """The RK4 step ``h`` (checked against the top frequency ``w_top``), the half-step times
    at which the cart is sampled, and the remedy named when a step is too large."""
    dt = float(tt[1] - tt[0])
    h = dt / sub
    remedy = f'more substeps (>= {int(np.ceil(dt * w_top / RK4_LIMIT))}), or method="dop853"'
    if h * w_top > RK4_LIMIT:
        raise ParameterError("substeps", f"h <= {RK4_LIMIT / w_top:.3g} s", h, detail=remedy)
    return h, tt[0] + h / 2 * np.arange(2 * sub * (tt.size - 1) + 1), remedy


def rk4_failed(
    status: int, tt: Array, step: int, h: float, w: float, sub: int, remedy: str
) -> None:
    """Raise for a nonzero RK4 kernel ``status`` (1 step too large, 2 not finite, 3 the
    spherical angles' singularity)."""
    if status:
        what = {1: "enough for the motion's current frequencies", 2: "a finite run"}
        raise ParameterError(
            "substeps",
            what.get(status, "a motion off the angles' singularity (cos b = 0)"),
            sub,
            detail=f"stopped at t={tt[0] + step * h:.6g} s ({w:.4g} rad/s); use {remedy}",
        )


@dataclass(frozen=True, repr=False)
class RigidSimulation(Simulation):
    """A planar simulation of a rigid-body chain: :class:`pendula.Simulation` with the
    bodies, whose energy includes the links' masses and every body's rotary inertia."""

    bodies: RigidBodies | None = None

    def _constants(self) -> tuple[Array, Array, Array]:
        b = self.bodies or RigidBodies.of(self.lengths.size)
        return body_constants(b, self.point_masses, self.lengths)

    @property
    def energy(self) -> Array:
        """Kinetic plus gravitational energy of the bodies, J."""
        mu, ms, inertia = self._constants()
        phi, dphi, ell = self.angles, self.angular_velocities, self.lengths
        s, c = np.sin(phi), np.cos(phi)
        # joint k's velocity: the cart's plus the links above it
        jx = self.cart_velocity[:, None] - np.cumsum(ell * dphi * c, axis=1) + ell * dphi * c
        jy = np.cumsum(ell * dphi * s, axis=1) - ell * dphi * s
        jh = -np.cumsum(ell * c, axis=1) + ell * c  # joint heights
        nv = jx * (-c) + jy * s  # v_joint . n_k
        kin = 0.5 * mu * (jx**2 + jy**2) + ms * dphi * nv + 0.5 * inertia * dphi**2
        pot = self.g * (mu * jh - ms * c)
        return np.asarray(np.sum(kin + pot, axis=1))

    def energy_drift(self) -> float:
        """``max |E(t) - E(0)| / |E(0) - E_rest|``."""
        mu, ms, _ = self._constants()
        jh = -np.concatenate(([0.0], np.cumsum(self.lengths)[:-1]))
        rest = self.g * float(np.sum(mu * jh - ms))
        e = self.energy
        return float(np.max(np.abs(e - e[0])) / max(abs(e[0] - rest), 1e-300))

    def __repr__(self) -> str:
        return "Rigid" + super().__repr__()


def simulate_rigid(
    chain: Chain,
    t: ArrayLike,
    excitation: Excitation | None = None,
    bodies: RigidBodies | None = None,
    damping: Damping | dict[str, Any] | None = None,
    phi0: ArrayLike | float = 0.0,
    dphi0: ArrayLike | float = 0.0,
    method: str = "dop853",
    rtol: float = 1e-9,
    atol: float = 1e-12,
    substeps: int | None = None,
) -> RigidSimulation:
    """Nonlinear planar simulation of ``chain`` with rigid-body links and bobs, O(n) a step.

    Parameters
    ----------
    bodies : RigidBodies, optional
        The links' and bobs' rigid-body values (default: the chain's own fields, or point
        masses).
    damping : Damping, optional
        Joint dampers and horizontal drag on each bob (as :func:`pendula.simulate`).
    method : {"dop853", "rk4"}
        Adaptive (``rtol``, ``atol``) or fixed-step RK4 (``substeps`` per output interval).

    Other parameters are those of :func:`pendula.simulate`.

    Examples
    --------
    >>> import numpy as np
    >>> from pendula import Chain
    >>> from pendula.time.bodies import RigidBodies
    >>> c = Chain.uniform(3, mass=0.2, length=0.3, payload=1.0)
    >>> b = RigidBodies.of(3, link_masses=0.05, bob_inertias=1e-4)
    >>> sim = simulate_rigid(c, np.linspace(0, 1, 51), bodies=b, phi0=0.3, rtol=1e-11)
    >>> bool(sim.energy_drift() < 1e-7), sim.angles.shape
    (True, (51, 3))
    """
    from .simulate import _grid, _initial, _memory, _planar

    n = chain.n
    tt = _grid(t, n)
    st = rigid_setup(chain, bodies, damping, method, rtol, atol, substeps)
    exc = as_excitation(excitation)
    p0 = _initial("phi0", phi0, n)
    v0 = _initial("dphi0", dphi0, n)
    mu, ms, inertia, c, cd = st.mu, st.ms, st.inertia, st.joints, st.drag
    k = rigid_kernels()
    info: dict[str, Any] = {}
    if method == "dop853":

        def f(time: float, y: Array) -> Array:
            _, xd, xdd = exc._pva(np.array([time]))
            acc = k.rhs_alloc(y[:n], y[n:], xdd[0], xd[0], mu, ms, inertia, chain.lengths,
                              chain.g, c, cd)  # fmt: skip
            if not np.isfinite(acc).all():
                raise ParameterError(
                    "phi0/dphi0", "a motion the integrator can follow", detail=f"t={time:.6g} s"
                )
            return np.concatenate((y[n:], acc))

        sol = dop853(f, tt, np.concatenate((p0, v0)), st.rtol, st.atol)
        phi, dphi = sol.y[:n].T.copy(), sol.y[n:].T.copy()
        info["nfev"] = int(sol.nfev)
    else:
        sub = st.substeps
        _memory(8.0 * tt.size * (4 * n + 8 + 4 * sub), "simulate_rigid (rk4)", "fewer samples")
        phi, dphi = _rk4(chain, tt, exc, mu, ms, inertia, c, cd, p0, v0, sub)
        info["substeps"] = sub
    return _planar(RigidSimulation, chain, tt, exc, phi, dphi, True, method, info, bodies=st.bodies)


def _rk4(
    chain: Chain,
    tt: Array,
    exc: Excitation,
    mu: Array,
    ms: Array,
    inertia: Array,
    c: Array,
    cd: Array,
    p0: Array,
    v0: Array,
    sub: int,
) -> tuple[Array, Array]:
    w_top = top_frequency_rigid(mu, ms, inertia, chain.lengths, chain.g)
    h, fine, remedy = rk4_grid(tt, sub, w_top)
    _, vel, acc = exc._pva(fine)
    rest = chain.g * np.cumsum(mu[::-1])[::-1]  # static joint forces
    phi, dphi, status, step, w = rigid_kernels().rk4(
        p0, v0, acc, vel, h, sub, tt.size, mu, ms, inertia, chain.lengths, chain.g, c, cd,
        rest, w_top, RK4_LIMIT,
    )  # fmt: skip
    rk4_failed(status, tt, step, h, w, sub, remedy)
    return phi, dphi
