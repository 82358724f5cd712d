"""Time-domain simulation of any chain, linear or fully nonlinear, O(n) per step.

* ``nonlinear=False`` (default ``method="newmark"``): the exact linear model in the beaded-
  string coordinates, ``m u'' + C_u u' + K_u u = m 1 x''``, integrated with the
  unconditionally stable average-acceleration Newmark scheme; the banded effective
  stiffness is factorised once (Cholesky), so each step is O(n). ``method="dop853"``
  integrates the same linear equations adaptively (``phi'' = e_1 x''/l_1 - M^-1 (K phi +
  C phi')``, tridiagonal products).
* ``nonlinear=True``: the full equations (the paper's Eq. 8) through the rod tensions
  (:mod:`pendula.time._nonlinear`), with ``method="dop853"`` (adaptive, ``rtol``/``atol``) or
  ``method="rk4"`` (fixed step: the output spacing divided by ``substeps``).

Results are time-first: ``angles[k, i]`` is link ``i + 1`` at ``t[k]``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.errors import ParameterError
from ..core.results import Result
from ..model.damping import Damping, as_damping
from ..model.linear import offsets_to_angles, to_banded
from .excitations import Excitation, as_excitation

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["Simulation", "simulate"]

Array = NDArray[np.float64]


@dataclass(frozen=True, repr=False)
class Simulation(Result):
    """A simulated motion on the time grid ``t`` (time first, one column per link)."""

    t: Array
    angles: Array
    angular_velocities: Array
    cart_position: Array
    cart_velocity: Array
    cart_acceleration: Array
    lengths: Array
    point_masses: Array
    g: float
    nonlinear: bool
    method: str
    info: dict[str, Any] = field(default_factory=dict)

    @property
    def offsets(self) -> Array:
        """Horizontal offset of each mass behind the cart, m (``sum l sin phi``)."""
        s = np.sin(self.angles) if self.nonlinear else self.angles
        return np.cumsum(s * self.lengths, axis=1)

    @property
    def positions(self) -> Array:
        """Absolute horizontal position of each mass, m."""
        return self.cart_position[:, None] - self.offsets

    @property
    def heights(self) -> Array:
        """Vertical position of each mass (0 at the cart, negative below), m."""
        c = np.cos(self.angles) if self.nonlinear else np.ones_like(self.angles)
        return -np.cumsum(c * self.lengths, axis=1)

    @property
    def horizontal_velocities(self) -> Array:
        """Absolute horizontal velocity of each mass, m/s."""
        c = np.cos(self.angles) if self.nonlinear else 1.0
        return self.cart_velocity[:, None] - np.cumsum(
            c * self.angular_velocities * self.lengths, axis=1
        )

    @property
    def accelerations(self) -> Array:
        """Absolute horizontal acceleration of each mass, m/s^2 (differentiated in time)."""
        return np.gradient(self.horizontal_velocities, self.t, axis=0)

    @property
    def energy(self) -> Array:
        """Kinetic plus gravitational energy of the masses, J (constant for a nonlinear
        run with the cart at rest and no damping)."""
        phi, dphi, ell = self.angles, self.angular_velocities, self.lengths
        vx = self.cart_velocity[:, None] - np.cumsum(ell * dphi * np.cos(phi), axis=1)
        vy = np.cumsum(ell * dphi * np.sin(phi), axis=1)
        y = -np.cumsum(ell * np.cos(phi), axis=1)
        m = self.point_masses
        return np.asarray(np.sum(m * (0.5 * (vx**2 + vy**2) + self.g * y), axis=1))

    def energy_drift(self) -> float:
        """``max |E(t) - E(0)| / |E(0) - E_rest|`` (relative to the initial excess energy)."""
        e = self.energy
        rest = -self.g * float(np.sum(self.point_masses * np.cumsum(self.lengths)))
        return float(np.max(np.abs(e - e[0])) / max(abs(e[0] - rest), 1e-300))

    def constraint_error(self) -> float:
        """Largest relative error of the rod lengths recomputed from the Cartesian positions
        of the masses (nonlinear runs). The angle coordinates satisfy the constraints by
        construction, so this stays at round-off; it checks the reconstruction."""
        if not self.nonlinear:
            return 0.0
        x = np.concatenate((self.cart_position[:, None], self.positions), axis=1)
        y = np.concatenate((np.zeros((self.t.size, 1)), self.heights), axis=1)
        lengths = np.hypot(np.diff(x, axis=1), np.diff(y, axis=1))
        return float(np.max(np.abs(lengths / self.lengths - 1)))

    def __repr__(self) -> str:
        kind = "nonlinear" if self.nonlinear else "linear"
        return (
            f"Simulation({kind}, {self.method}, {self.t.size} samples to t={self.t[-1]:.4g} s, "
            f"{self.angles.shape[1]} links)"
        )

    def to_xarray(self) -> Any:
        import xarray as xr

        dims = ("time", "mass")
        return xr.Dataset(
            {
                "angle": (dims, self.angles, {"units": "rad"}),
                "angular_velocity": (dims, self.angular_velocities, {"units": "rad/s"}),
                "offset": (dims, self.offsets, {"units": "m"}),
                "position": (dims, self.positions, {"units": "m"}),
                "cart_position": ("time", self.cart_position, {"units": "m"}),
                "cart_acceleration": ("time", self.cart_acceleration, {"units": "m/s^2"}),
            },
            coords={
                "time": ("time", self.t, {"units": "s"}),
                "mass": np.arange(1, self.angles.shape[1] + 1),
            },
            attrs={"nonlinear": int(self.nonlinear), "method": self.method},
        )

    def plot(self, ax: Any = None, *, masses: Any = "payload", quantity: str = "angle") -> Any:
        """Time histories of ``quantity`` ("angle", "offset", "position") of ``masses``."""
        from ..plotting.time import plot_simulation

        return plot_simulation(self, ax=ax, masses=masses, quantity=quantity)

    def snapshots(self, times: ArrayLike, ax: Any = None, scale: float = 1.0) -> Any:
        """The deflected chain at the given times."""
        from ..plotting.time import plot_snapshots

        return plot_snapshots(self, times, ax=ax, scale=scale)

    def animate(
        self, path: str, fps: int = 25, scale: float = 1.0, every: int | None = None
    ) -> Any:
        """Write an animated GIF (or MP4 when ffmpeg is available) of the motion; by default
        in real time (see :func:`pendula.plotting.time.animate`)."""
        from ..plotting.time import animate

        return animate(self, path, fps=fps, scale=scale, every=every)


def _string_damping(chain: Chain, d: Damping) -> Any:
    from scipy.sparse import diags

    lin = chain.linear()
    n = chain.n
    Ku = diags(
        [
            lin.string_stiffness_offdiagonal,
            lin.string_stiffness_diagonal,
            lin.string_stiffness_offdiagonal,
        ],
        [-1, 0, 1],
        format="csr",
    )
    C = d.alpha * diags([chain.point_masses], [0]) + d.beta * Ku
    if d.has_joints:
        cd, co = d.phi_damping_tridiagonal(chain)
        Cphi = diags([co, cd, co], [-1, 0, 1], format="csr")
        # phi = L^-1 u with L^-1 = diag(1/l) (I - shift): phi_i = (u_i - u_{i-1}) / l_i
        Binv = diags([1 / chain.lengths], [0]) @ diags([np.ones(n), -np.ones(n - 1)], [0, -1])
        C = C + (Binv.T @ Cphi @ Binv)
    return Ku, C.tocsr()


def _newmark(
    chain: Chain,
    t: Array,
    exc: Excitation,
    d: Damping,
    phi0: Array,
    dphi0: Array,
    progress: Callable[[int, int], None] | None,
) -> tuple[Array, Array]:
    from scipy.linalg import cho_solve_banded, cholesky_banded

    n = chain.n
    m = chain.point_masses
    Ku, C = _string_damping(chain, d)
    dt = float(t[1] - t[0])
    beta, gamma = 0.25, 0.5
    Keff = Ku + (gamma / (beta * dt)) * C
    Keff = Keff + _diag(m / (beta * dt * dt), n)
    bw = 2 if d.has_joints else 1
    factor = cholesky_banded(to_banded(Keff, bw, 0), lower=True)
    acc = exc.acceleration(t)
    u = np.cumsum(chain.lengths * phi0)
    vel = np.cumsum(chain.lengths * dphi0)
    a = (m * acc[0] - C @ vel - Ku @ u) / m
    U = np.empty((t.size, n))
    V = np.empty((t.size, n))
    U[0], V[0] = u, vel
    c1, c2, c3 = 1 / (beta * dt * dt), 1 / (beta * dt), 1 / (2 * beta) - 1
    d1, d2, d3 = gamma / (beta * dt), gamma / beta - 1, dt * (gamma / (2 * beta) - 1)
    for k in range(1, t.size):
        rhs = m * acc[k] + m * (c1 * u + c2 * vel + c3 * a) + C @ (d1 * u + d2 * vel + d3 * a)
        u_new = cho_solve_banded((factor, True), rhs, check_finite=False)
        a_new = c1 * (u_new - u) - c2 * vel - c3 * a
        vel = vel + dt * ((1 - gamma) * a + gamma * a_new)
        u, a = u_new, a_new
        U[k], V[k] = u, vel
        if progress and (k % 256 == 0 or k == t.size - 1):
            progress(k, t.size - 1)
    return offsets_to_angles(U, chain.lengths), offsets_to_angles(V, chain.lengths)


def _diag(values: Array, n: int) -> Any:
    from scipy.sparse import diags

    return diags([values], [0], shape=(n, n))


def _ivp(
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
    from scipy.integrate import solve_ivp

    n = chain.n
    m, ell, g = chain.point_masses, chain.lengths, chain.g
    c = d.joint_coefficients(n) if d.has_joints else np.zeros(n)
    if nonlinear:
        from ._nonlinear import kernels

        rhs = kernels()["rhs_alloc"]

        def f(tt: float, y: Array) -> Array:
            xdd = float(exc.acceleration(np.array([tt]))[0])
            return np.concatenate((y[n:], rhs(y[:n], y[n:], xdd, m, ell, g, c)))
    else:
        lin = chain.linear()
        lo, di, up = lin.system_tridiagonal()
        cd, co = d.phi_damping_tridiagonal(chain)
        md, mo = lin.minv_diagonal, lin.minv_offdiagonal

        def tri(dg: Array, lw: Array, upp: Array, x: Array) -> Array:
            out = dg * x
            out[1:] += lw * x[:-1]
            out[:-1] += upp * x[1:]
            return out

        def f(tt: float, y: Array) -> Array:
            phi, dphi = y[:n], y[n:]
            xdd = float(exc.acceleration(np.array([tt]))[0])
            acc = -tri(di, lo, up, phi) - d.alpha * dphi - d.beta * tri(di, lo, up, dphi)
            if d.has_joints:
                acc -= tri(md, mo, mo, tri(cd, co, co, dphi))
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
    if not sol.success:  # pragma: no cover - solver failure
        raise ParameterError("t", "a span the integrator can cover", detail=sol.message)
    return sol.y[:n].T.copy(), sol.y[n:].T.copy(), {"nfev": int(sol.nfev)}


def simulate(
    chain: Chain,
    t: ArrayLike,
    excitation: Excitation | None = None,
    nonlinear: bool = False,
    damping: Damping | dict[str, Any] | None = None,
    phi0: ArrayLike | float = 0.0,
    dphi0: ArrayLike | float = 0.0,
    method: str | None = None,
    rtol: float = 1e-9,
    atol: float = 1e-12,
    substeps: int = 1,
    progress: Callable[[int, int], None] | None = None,
) -> Simulation:
    """Simulate ``chain`` driven by ``excitation`` (the cart's motion) on the grid ``t``.

    Parameters
    ----------
    t : array_like
        Uniformly spaced output times, s, increasing.
    excitation : Excitation, optional
        The cart's motion (default: at rest).
    nonlinear : bool
        Integrate the full nonlinear equations.
    damping : Damping, optional
        Joint dampers and Rayleigh damping (linear); joint dampers (nonlinear).
    phi0, dphi0 : float or array_like
        Initial angles (rad) and angular velocities (rad/s).
    method : {"newmark", "dop853", "rk4"}, optional
        Default ``"newmark"`` (linear) or ``"dop853"`` (nonlinear).
    rtol, atol : float
        Tolerances of ``"dop853"``.
    substeps : int
        RK4 steps per output interval.

    Examples
    --------
    >>> import numpy as np
    >>> from pendula import Chain
    >>> c = Chain.uniform(3, mass=0.2, length=0.3, payload=1.0)
    >>> sim = c.simulate(np.linspace(0, 2, 201), phi0=0.01)
    >>> sim.angles.shape
    (201, 3)
    """
    tt = v.finite_array("t", t)
    if tt.ndim != 1 or tt.size < 2:
        raise ParameterError("t", "a 1-D grid of at least 2 times")
    steps = np.diff(tt)
    if not np.all(steps > 0) or not np.allclose(steps, steps[0], rtol=1e-6, atol=0):
        raise ParameterError("t", "uniformly spaced and increasing")
    exc = as_excitation(excitation)
    d = as_damping(damping)
    n = chain.n
    p0 = np.broadcast_to(np.asarray(phi0, dtype=float), (n,)).copy()
    v0 = np.broadcast_to(np.asarray(dphi0, dtype=float), (n,)).copy()
    if not (np.isfinite(p0).all() and np.isfinite(v0).all()):
        raise ParameterError("phi0/dphi0", "finite")
    if d.zeta > 0:
        raise ParameterError("damping", "joint or Rayleigh damping in the time domain (not modal)")
    method = method or ("dop853" if nonlinear else "newmark")
    if method not in ("newmark", "dop853", "rk4"):
        raise ParameterError("method", "one of 'newmark', 'dop853', 'rk4'", method)
    info: dict[str, Any] = {}
    if method == "newmark":
        if nonlinear:
            raise ParameterError("method", "'dop853' or 'rk4' for nonlinear runs", method)
        phi, dphi = _newmark(chain, tt, exc, d, p0, v0, progress)
    elif method == "dop853":
        if nonlinear and (d.alpha or d.beta):
            raise ParameterError("damping", "joint dampers only for nonlinear runs")
        phi, dphi, info = _ivp(chain, tt, exc, d, p0, v0, nonlinear, rtol, atol)
    else:
        if not nonlinear:
            raise ParameterError("method", "'newmark' or 'dop853' for linear runs", method)
        if d.alpha or d.beta:
            raise ParameterError("damping", "joint dampers only for nonlinear runs")
        phi, dphi = _rk4(chain, tt, exc, d, p0, v0, v.positive_int("substeps", substeps))
        info["substeps"] = substeps
    x, xd, xdd = (exc.position(tt), exc.velocity(tt), exc.acceleration(tt))
    return Simulation(
        t=tt,
        angles=phi,
        angular_velocities=dphi,
        cart_position=x,
        cart_velocity=xd,
        cart_acceleration=xdd,
        lengths=chain.lengths,
        point_masses=chain.point_masses,
        g=chain.g,
        nonlinear=nonlinear,
        method=method,
        info=info,
    )


def _rk4(
    chain: Chain, t: Array, exc: Excitation, d: Damping, phi0: Array, dphi0: Array, substeps: int
) -> tuple[Array, Array]:
    from ._nonlinear import kernels

    h = float(t[1] - t[0]) / substeps
    wmax = (
        float(chain.modes(k=chain.n).omega[-1])
        if chain.n <= 2000
        else float(np.sqrt(chain.linear().symmetric_tridiagonal[0].max() * 2))
    )
    if h * wmax > 2.5:  # RK4 is stable up to about 2.8 on the imaginary axis
        raise ParameterError(
            "t spacing / substeps",
            f"<= {2.5 / wmax:.3g} s to resolve the highest natural frequency "
            f"({wmax:.4g} rad/s) with RK4",
            h,
        )
    fine = t[0] + h / 2 * np.arange(2 * substeps * (t.size - 1) + 1)
    acc = exc.acceleration(fine)
    n = chain.n
    c = d.joint_coefficients(n) if d.has_joints else np.zeros(n)
    return kernels()["rk4"](
        phi0, dphi0, acc, h, substeps, t.size, chain.point_masses, chain.lengths, chain.g, c
    )
