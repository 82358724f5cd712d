"""Time-domain simulation of any chain, linear or fully nonlinear, O(n) per step.

* ``nonlinear=False`` (default ``method="newmark"``): the exact linear model in the beaded-
  string coordinates, ``m u'' + C_u u' + K_u u = m 1 x'' + c x'`` (``c`` the drag), integrated
  with the unconditionally stable average-acceleration Newmark scheme; the banded effective
  stiffness is factorised once (Cholesky), so each step is O(n). The inner step is chosen
  for a stated phase error (see :mod:`pendula.time._newmark`). ``method="dop853"``
  integrates the same linear equations adaptively (tridiagonal products).
* ``nonlinear=True``: the full equations (the paper's Eq. 8) through the rod tensions
  (:mod:`pendula.time._nonlinear_jit`), with ``method="dop853"`` (adaptive, ``rtol``/``atol``)
  or ``method="rk4"`` (fixed step: the output spacing divided by ``substeps``). A chain
  with rigid-body fields (link masses or inertias, bob inertias) takes the articulated-body
  kernels of :func:`pendula.simulate_rigid` instead (O(n) too).

Results are time-first: ``angles[k, i]`` is link ``i + 1`` at ``t[k]``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.errors import ParameterError, TooLargeError
from ..core.units import check_memory
from ..model.damping import Damping, as_damping
from ._integrate import ivp, rk4
from ._newmark import newmark, newmark_substeps, top_frequency
from .bodies import RigidBodies
from .excitations import Excitation, as_excitation
from .simulation import Simulation

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["Simulation", "simulate"]

S = TypeVar("S", bound=Simulation)

Array = NDArray[np.float64]

_METHODS = ("newmark", "dop853", "rk4")


def _tolerance(name: str, value: Any, low: float, high: float) -> float:
    if isinstance(value, bool):
        raise ParameterError(name, f"a number in [{low:g}, {high:g}]", value)
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(name, f"a number in [{low:g}, {high:g}]", value) from None
    if not (np.isfinite(x) and low <= x <= high):
        raise ParameterError(name, f"a finite number in [{low:g}, {high:g}]", value)
    return x


def _initial(name: str, value: Any, n: int) -> Array:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, f"a number or {n} numbers (rad or rad/s)", value) from None
    if a.ndim > 1 or (a.ndim == 1 and a.size not in (1, n)):
        raise ParameterError(name, f"a number or {n} numbers (one per link)", value)
    out = np.broadcast_to(a.reshape(-1) if a.ndim else a, (n,)).astype(float)
    if not np.isfinite(out).all():
        raise ParameterError(name, "finite", value)
    return out


def _memory(nbytes: float, what: str, remedy: str) -> None:
    """:func:`check_memory` with the remedy that fits a simulation."""
    try:
        check_memory(nbytes, what)
    except TooLargeError as exc:
        raise TooLargeError(str(exc).split("; use the")[0] + "; " + remedy) from None


def _planar(
    cls: type[S], chain: Chain, tt: Array, exc: Excitation, phi: Array, dphi: Array,
    nonlinear: bool, method: str, info: dict[str, Any], **extra: Any,
) -> S:  # fmt: skip
    """The planar result ``cls`` (:class:`Simulation` or a subclass with ``extra`` fields)."""
    x, xd, xdd = exc._pva(tt)
    return cls(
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
        **extra,
    )


def _grid(t: ArrayLike, n: int) -> Array:
    try:
        size = int(np.size(t))
    except (TypeError, ValueError):  # pragma: no cover - numpy sizes anything
        size = 0
    # outputs: angles, velocities and their offset forms, plus the cart's three signals
    _memory(
        8.0 * size * (4 * n + 8),
        f"simulate ({size} samples x {n} links)",
        "store fewer samples (a coarser or shorter t; the inner step does not depend on it)",
    )
    tt = v.finite_array("t", t)
    if tt.ndim != 1 or tt.size < 2:
        raise ParameterError("t", "a 1-D grid of at least 2 times", f"{tt.size} values")
    steps = np.diff(tt)
    if not np.all(steps > 0) or not np.allclose(steps, steps[0], rtol=1e-6, atol=0):
        raise ParameterError("t", "uniformly spaced and increasing")
    return tt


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
    substeps: int | None = None,
    phase_error: float = 1e-3,
    progress: Callable[[int, int], None] | None = None,
) -> Simulation:
    """Simulate ``chain`` driven by ``excitation`` (the cart's motion) on the grid ``t``.

    Parameters
    ----------
    t : array_like
        Uniformly spaced output times, s, increasing (at least 2).
    excitation : Excitation, optional
        The cart's motion (default: at rest).
    nonlinear : bool
        Integrate the full nonlinear equations.
    damping : Damping, optional
        Joint dampers, drag (dampers from each mass to the ground on its absolute
        horizontal velocity) and Rayleigh damping (linear); joint dampers and drag
        (nonlinear, where the drag force is horizontal: ``-c_i X_i'``). Modal damping is
        refused (it has no time-domain form here).
    phi0, dphi0 : float or array_like
        Initial angles (rad) and angular velocities (rad/s), one value or one per link.
    method : {"newmark", "dop853", "rk4"}, optional
        Default ``"newmark"`` (linear) or ``"dop853"`` (nonlinear).
    rtol, atol : float
        Tolerances of ``"dop853"``: ``rtol`` in [1e-13, 0.1], ``atol`` in [1e-300, 1].
    substeps : int, optional
        Inner steps per output interval. Newmark: default chosen for ``phase_error``;
        RK4: default 1.
    phase_error : float
        Newmark's bound on the phase error, rad, in [1e-9, 0.5] (default 1e-3: about 0.1 %
        of the response). Newmark lags the phase of a mode at ``w`` by
        ``w h - 2 arctan(w h / 2) ~ (w h)^3 / 12`` per step of ``h`` (its period error is
        ``(w h)^2 / 12``), so ``T w^3 h^2 / 12`` over a run of ``T`` s, and errs on a forced
        response at ``w`` by ``(w h)^2 / 12``. The inner step keeps both below
        ``phase_error``: the accumulated lag at the highest natural frequency below the
        excitation's band edge (:meth:`Excitation.max_frequency` at the level
        ``phase_error``; the top frequency when the band reaches past it or the chain starts
        away from rest), the forced error at the band edge (at most the top frequency). The
        old default, one step per output, was a full radian off after 10 s at
        ``w dt = 0.3``, ``w = 13`` rad/s; now 32 substeps give 9.3e-4 there (measured, a
        single pendulum against its closed form). ``info`` reports the substeps, the
        frequencies and the predicted phase error; a run needing more than
        :data:`pendula.time._newmark.MAX_WORK` link-steps is refused (TooLargeError). The
        scheme is solved for the accelerations, so it stays second order down to ~1e-10.
        The cart's acceleration enters each inner step as its mean over the step (from the
        cart's velocity), so a jump of the acceleration between steps (a trapezoidal,
        shaped or minimum-time move) is an exact impulse and the scheme stays second order.
    progress : callable, optional
        Called as ``progress(done, total)`` (linear Newmark runs).

    Raises
    ------
    ParameterError
        A bad argument (named in the message), or an RK4 step too long for the motion's
        current frequencies (the message names the remedy: more substeps or DOP853).
    TooLargeError
        The outputs would exceed the memory limit, or Newmark would need too many steps.

    Examples
    --------
    >>> import numpy as np
    >>> from pendula import Chain
    >>> c = Chain.uniform(3, mass=0.2, length=0.3, payload=1.0)
    >>> sim = c.simulate(np.linspace(0, 2, 201), phi0=0.01)
    >>> sim.angles.shape, sim.info["phase_error"] <= 1e-3
    ((201, 3), True)
    """
    n = chain.n
    tt = _grid(t, n)
    if not isinstance(nonlinear, (bool, np.bool_)):
        raise ParameterError("nonlinear", "True or False", nonlinear)
    nonlinear = bool(nonlinear)
    if method is not None and (not isinstance(method, str) or method not in _METHODS):
        raise ParameterError("method", "one of 'newmark', 'dop853', 'rk4'", method)
    method = method or ("dop853" if nonlinear else "newmark")
    sub_in = None if substeps is None else v.positive_int("substeps", substeps)
    rt = _tolerance("rtol", rtol, 1e-13, 0.1)
    at = _tolerance("atol", atol, 1e-300, 1.0)
    perr = _tolerance("phase_error", phase_error, 1e-9, 0.5)
    if progress is not None and not callable(progress):
        raise ParameterError("progress", "a callable progress(done, total) or None", progress)
    exc = as_excitation(excitation)
    d = as_damping(damping)
    if d.has_drag:
        d.drag_coefficients(n)  # the count must match the masses
    if d.has_joints:
        d.joint_coefficients(n)
    p0 = _initial("phi0", phi0, n)
    v0 = _initial("dphi0", dphi0, n)
    if d.zeta > 0:
        raise ParameterError(
            "damping", "joint, drag or Rayleigh damping in the time domain (not modal)"
        )
    if method == "newmark" and nonlinear:
        raise ParameterError("method", "'dop853' or 'rk4' for nonlinear runs", method)
    if method == "rk4" and not nonlinear:
        raise ParameterError("method", "'newmark' or 'dop853' for linear runs", method)
    if nonlinear and (d.alpha or d.beta):
        raise ParameterError("damping", "joint dampers and drag only for nonlinear runs")
    if nonlinear and not (bodies := RigidBodies.from_chain(chain)).is_point_mass:
        from .rigid import simulate_rigid  # links with mass or inertia: O(n) rigid bodies

        return simulate_rigid(chain, tt, exc, bodies, d, p0, v0, method, rt, at, sub_in)
    if chain.is_rigid:
        from ..model.rigid import require_point_masses

        require_point_masses(
            chain,
            "a linear simulation (nonlinear=True or --nonlinear runs the rigid-body dynamics)",
        )
    if method == "rk4":  # the cart's acceleration and velocity at every half step
        nbytes = 8.0 * tt.size * (4 * n + 8 + 4 * (sub_in or 1))
        _memory(
            nbytes,
            f"simulate ({tt.size} samples x {n} links, rk4 half steps)",
            'fewer substeps or samples, or method="dop853"',
        )
    info: dict[str, Any] = {}
    dt = float(tt[1] - tt[0])
    if method == "newmark":
        free = bool(np.any(p0) or np.any(v0))
        sub, info = newmark_substeps(chain, exc, dt, tt.size, free, perr, sub_in)
        phi, dphi = newmark(chain, tt, exc, d, p0, v0, sub, progress)
    elif method == "dop853":
        phi, dphi, info = ivp(chain, tt, exc, d, p0, v0, nonlinear, rt, at)
    else:
        sub = sub_in or 1
        phi, dphi = rk4(chain, tt, exc, d, p0, v0, sub, top_frequency(chain))
        info["substeps"] = sub
    return _planar(Simulation, chain, tt, exc, phi, dphi, nonlinear, method, info)
