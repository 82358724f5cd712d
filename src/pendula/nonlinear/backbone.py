"""Backbone curves: the free periodic oscillations of a mode at growing amplitude.

With the cart at rest the equations are autonomous: a periodic orbit is fixed only up to
a shift in time, and its frequency is an unknown. Harmonic balance then solves for the
coefficients, the frequency ``omega`` and an unfolding parameter ``kappa`` (a drag
``kappa m_i`` on every mass), with two extra conditions: the phase (the ``sin theta``
coefficient of the reference link's angle is zero) and the amplitude (its angle at
``t = 0``, the turning point, equals the requested one). A periodic orbit of the undamped
chain has ``kappa = 0`` (the drag would dissipate energy every period); the computed
``kappa`` is the truncation's residue and is reported as a check.

The phase condition pins one unknown; the Jacobian, singular along the time shift, is made
regular without leaving the band by adding ``sigma`` on that unknown's diagonal, which the
pinned value makes exact (``J dz = (J + sigma e_p e_p^T) dz - sigma e_p dz_p``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.errors import ParameterError
from ..core.results import Result
from ..core.units import check_unit, from_rad_s
from ..model.damping import Damping
from ._banded import bordered_solve
from .newton import MAX_ITER, TOL, NoConvergence, converged, relative_step
from .system import HBSystem

__all__ = ["Backbone", "backbone"]

Array = NDArray[np.float64]


@dataclass(frozen=True, repr=False)
class Backbone(Result):
    """A backbone curve: frequency of free oscillation against amplitude.

    Attributes
    ----------
    amplitudes : ndarray
        The reference link's largest angle, rad.
    omega : ndarray
        Frequency of the free oscillation, rad/s.
    frequencies : ndarray
        The same in ``unit``.
    unit : str
    mode : int
        Mode number (1 = lowest) the curve starts from.
    reference : int
        Link number (1 = top) whose angle measures the amplitude.
    linear_omega : float
        The mode's linear natural frequency, rad/s.
    kappa : ndarray
        The unfolding drag per unit mass, 1/s (zero for an exact periodic orbit).
    harmonics : int
    turning_angles : ndarray, shape (amplitudes, n)
        Every link's angle at ``t = 0``, where the reference link turns (all rates are
        zero there for a mode that swings in phase or in opposition), rad.
    """

    amplitudes: Array
    omega: Array
    frequencies: Array
    unit: str
    mode: int
    reference: int
    linear_omega: float
    kappa: Array
    harmonics: int
    turning_angles: Array

    def __repr__(self) -> str:
        return (
            f"Backbone(mode {self.mode}, {self.amplitudes.size} amplitudes "
            f"{self.amplitudes[0]:.3g}..{self.amplitudes[-1]:.3g} rad, "
            f"omega/omega_lin {self.omega[0] / self.linear_omega:.6f}.."
            f"{self.omega[-1] / self.linear_omega:.6f})"
        )

    def to_xarray(self) -> Any:
        import xarray as xr

        return xr.Dataset(
            {
                "omega": ("amplitude", self.omega, {"units": "rad/s"}),
                "frequency": ("amplitude", self.frequencies, {"units": self.unit}),
                "kappa": ("amplitude", self.kappa, {"units": "1/s"}),
            },
            coords={"amplitude": ("amplitude", self.amplitudes, {"units": "rad"})},
            attrs={"mode": self.mode, "reference_link": self.reference,
                   "linear_omega": self.linear_omega, "harmonics": self.harmonics},
        )  # fmt: skip

    def plot(self, ax: Any = None) -> Any:
        """Frequency against amplitude. Returns the figure."""
        from ..plotting.nonlinear import plot_backbone

        return plot_backbone(self, ax=ax)


def _solve(
    s: HBSystem, z: Array, omega: float, kappa: float, pin: int, ell: Array, theta: float
) -> tuple[Array, float, float]:
    """Newton on the free equations with the phase and amplitude conditions."""
    e_p = np.zeros(s.size)
    e_p[pin] = 1.0
    rows = np.vstack((e_p, ell))
    prev = np.inf
    for _ in range(MAX_ITER):
        R = s.residual(z, omega, 0.0, kappa)
        lu = s.factor(z, omega, 0.0, kappa, pin=pin)
        C = np.column_stack(
            (s.parameter_derivative(z, omega, 0.0, kappa, "omega"),
             s.parameter_derivative(z, omega, 0.0, kappa, "kappa"))
        )  # fmt: skip
        d_p = -z[pin]
        f = -R + e_p * d_p  # sigma = 1 on the pinned diagonal
        g = np.array([d_p, theta - ell @ z])
        dz, dmu = bordered_solve(lu, C, rows, np.zeros((2, 2)), f, g)
        if not (np.all(np.isfinite(dz)) and np.all(np.isfinite(dmu))):
            raise NoConvergence("not finite")
        z = z + dz
        omega += float(dmu[0])
        kappa += float(dmu[1])
        step = max(relative_step(dz, z), abs(dmu[0]) / omega)
        if converged(step, prev, TOL):
            return z, omega, kappa
        prev = step
    raise NoConvergence("no convergence")


def backbone(
    chain: Any,
    amplitudes: ArrayLike,
    mode: int = 1,
    harmonics: int = 9,
    unit: str = "rad/s",
    reference: int | None = None,
    samples: int | None = None,
) -> Backbone:
    """The backbone curve of ``mode``: its free oscillation's frequency at each amplitude.

    Parameters
    ----------
    chain : Chain
        A point-mass chain.
    amplitudes : array_like
        Largest angles of the reference link, rad, in (0, 3) (increasing order is used).
    mode : int
        Mode number, 1 = lowest.
    harmonics : int
        Harmonics of the balance, 1..60.
    unit : {"rad/s", "hz", "Omega"}
    reference : int, optional
        Link number (1 = top) whose angle sets the amplitude; default the link with the
        largest angle in the mode's shape.
    samples : int, optional
        Time samples per period of the AFT evaluation (default ``8 (H + 1)``).

    Examples
    --------
    >>> import numpy as np
    >>> from pendula import Chain
    >>> from scipy.special import ellipk
    >>> b = backbone(Chain([1.0], [1.0]), [1.0], harmonics=15)
    >>> exact = np.pi / (2 * ellipk(np.sin(0.5) ** 2)) * np.sqrt(9.81)
    >>> bool(abs(b.omega[0] / exact - 1) < 1e-10)
    True
    """
    from ._setup import check_chain, check_harmonics

    check_chain(chain)
    unit = check_unit(unit)
    H = check_harmonics(harmonics)
    mode = v.positive_int("mode", mode)
    if mode > chain.n:
        raise ParameterError("mode", f"an integer from 1 to {chain.n}", mode)
    amps = np.sort(v.positive_array("amplitudes", amplitudes))
    if amps[-1] >= 3.0:
        raise ParameterError("amplitudes", "angles in (0, 3) rad", float(amps[-1]))
    s = HBSystem.from_chain(chain, Damping(), H, samples)
    modes = chain.modes(shapes=True)
    shape = np.asarray(modes.angles)[mode - 1]
    w_lin = float(modes.omega[mode - 1])
    if reference is None:
        ref = int(np.argmax(np.abs(shape)))
    else:
        ref = v.positive_int("reference", reference) - 1
        if ref >= chain.n:
            raise ParameterError("reference", f"a link number from 1 to {chain.n}", reference)
        if abs(shape[ref]) < 1e-6 * np.max(np.abs(shape)):
            raise ParameterError("reference", "a link that moves in this mode", reference)
    B = 3 * s.N
    pin = ref * B + 2  # b1 of the reference angle
    ell = np.zeros(s.size)
    ell[ref * B + np.concatenate(([0], np.arange(1, s.N, 2)))] = 1.0  # phi_ref(t = 0)

    def linear_guess(theta: float) -> Array:
        phi = np.zeros((chain.n, s.N))
        phi[:, 1] = theta * shape / shape[ref]
        X = np.zeros_like(phi)
        X[:, 1] = -np.cumsum(chain.lengths * phi[:, 1])
        return s.join(phi, np.zeros_like(phi), X)

    out_w, out_k, out_p = [], [], []
    theta0 = min(float(amps[0]), 1e-3)
    z, omega, kappa = _solve(s, linear_guess(theta0), w_lin, 0.0, pin, ell, theta0)
    prev = theta0
    for target in amps:
        step = target - prev
        done = prev
        tries = 0
        while done < target:
            nxt = min(done + step, target)
            try:
                z2, w2, k2 = _solve(s, z * (nxt / done), omega, kappa, pin, ell, nxt)
            except NoConvergence:
                step *= 0.5
                tries += 1
                if tries > 30:
                    raise
                continue
            z, omega, kappa, done = z2, w2, k2, nxt
        prev = target
        out_w.append(omega)
        out_k.append(kappa)
        phi = s.split(z)[0]
        out_p.append(phi[:, 0] + phi[:, 1::2].sum(axis=1))
    w_arr = np.asarray(out_w)
    return Backbone(
        amplitudes=amps, omega=w_arr, frequencies=from_rad_s(w_arr, unit, chain.omega0),
        unit=unit, mode=mode, reference=ref + 1, linear_omega=w_lin,
        kappa=np.asarray(out_k), harmonics=H, turning_angles=np.asarray(out_p),
    )  # fmt: skip
