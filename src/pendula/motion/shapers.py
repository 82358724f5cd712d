"""Command (input) shapers: sequences of impulses whose convolution with a command leaves
no residual vibration at chosen modes.

A shaper is impulses of ``amplitudes`` A_i (summing to 1) at ``times`` t_i. Convolved with
any command, it multiplies the residual vibration of a mode (omega, zeta) by the classical
percentage residual vibration (Singer & Seering 1990)

    V(omega, zeta) = exp(-zeta omega t_N) sqrt(C^2 + S^2),
    C = sum A_i exp(zeta omega t_i) cos(omega_d t_i),  S = ... sin(omega_d t_i),

``omega_d = omega sqrt(1 - zeta^2)``.

>>> s = Shaper.zv(2.0)
>>> [round(float(x), 4) for x in s.times], [float(a) for a in s.amplitudes]
([0.0, 1.5708], [0.5, 0.5])
>>> float(s.residual_vibration(2.0)) < 1e-12
True
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.errors import ParameterError, TooLargeError
from ..core.results import Result

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain
    from ..model.damping import Damping
    from ..time._excitation import Excitation
    from .shaped import ShapedExcitation

__all__ = ["Shaper", "damping_ratio", "check_impulses", "MAX_IMPULSES", "PERIODS"]

Array = NDArray[np.float64]
#: Most entries of a simultaneous shaper's linear program (rows x impulses; 80 MB dense).
MAX_LP_ENTRIES = 1e7


def damping_ratio(zeta: Any) -> float:
    """``zeta`` as a float in [0, 1), or a ParameterError."""
    if isinstance(zeta, bool):
        raise ParameterError("zeta", "a number in [0, 1)", zeta)
    z = v.nonnegative_scalar("zeta", zeta)
    if z >= 1:
        raise ParameterError("zeta", "a number in [0, 1) (an underdamped mode)", zeta)
    return z


#: Shortest and longest period of a designed shaper's mode, s: impulses closer than 1e-12 s
#: merge (:class:`Shaper`), and a period above 1e9 s (32 years) is no move's.
PERIODS = (1e-9, 1e9)
#: Most impulses of a shaper built by convolution (each convolved mode multiplies the count):
#: 2**16 impulses keep a shaped move's evaluation (impulses x samples) within seconds.
MAX_IMPULSES = 2**16
#: Most derivative conditions of a ZV-D^k shaper: its binomial amplitudes C(k+1, i) / 2^(k+1)
#: overflow a float past k ~ 1000, and k = 20 is already insensitive over about +-90 %.
MAX_DERIVATIVES = 20


def _omega(omega: Any, name: str = "omega") -> float:
    lo, hi = 2 * np.pi / PERIODS[1], 2 * np.pi / PERIODS[0]
    allowed = f"a frequency from {lo:.3g} to {hi:.3g} rad/s (periods of 1 ns to 1e9 s)"
    if isinstance(omega, bool):
        raise ParameterError(name, allowed, omega)
    w = v.positive_scalar(name, omega)
    if not lo <= w <= hi:
        raise ParameterError(name, allowed, omega)
    return w


def check_impulses(count: float, name: str) -> None:
    """Refuse a convolution of more than :data:`MAX_IMPULSES` impulses, naming ``name``."""
    if count > MAX_IMPULSES:
        core = (
            f"{name}: the convolved shaper would have up to {count:.3g} impulses, above "
            f"{MAX_IMPULSES} (each convolved mode multiplies them)"
        )
        err = TooLargeError(
            f"{core}; cancel fewer modes, or use simultaneous=True (one shaper for all modes)"
        )
        err.core = core
        raise err


def _k(zeta: float) -> float:
    return float(np.exp(-zeta * np.pi / np.sqrt(1 - zeta * zeta)))


def _cs(times: Array, amps: Array, omega: Array, zeta: float) -> tuple[Array, Array, Array]:
    """C, S and the decay factor exp(-zeta omega t_N), each of omega's shape."""
    w = omega[..., None]
    wd = w * np.sqrt(1 - zeta * zeta)
    # exp(zeta w (t_i - t_N)) keeps every factor <= 1 (no overflow for large zeta w t)
    e = amps * np.exp(zeta * w * (times - times[-1]))
    return (e * np.cos(wd * times)).sum(-1), (e * np.sin(wd * times)).sum(-1), e


@dataclass(frozen=True, repr=False)
class Shaper(Result):
    """Impulses of ``amplitudes`` (summing to 1) at ``times`` (s, from 0, increasing).

    Attributes
    ----------
    times : ndarray
        Impulse times, s; ``times[0] == 0``.
    amplitudes : ndarray
        Impulse amplitudes, summing to 1.
    kind : str
        How it was designed ("zv", "zvd", "ei", "ei2", "zv*zvd", ...).
    modes : ndarray
        The design frequencies, rad/s (one per convolved factor).
    zetas : ndarray
        The design damping ratios.
    """

    times: Any
    amplitudes: Any
    kind: str = "custom"
    modes: Any = field(default_factory=lambda: np.zeros(0))
    zetas: Any = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self) -> None:
        t = v.finite_array("times", self.times)
        a = v.finite_array("amplitudes", self.amplitudes)
        if t.ndim != 1 or a.shape != t.shape or t.size == 0:
            raise ParameterError("times, amplitudes", "1-D arrays of the same length >= 1")
        order = np.argsort(t, kind="stable")
        t, a = t[order], a[order]
        if t[0] < 0:
            raise ParameterError("times", "times >= 0", float(t[0]))
        if abs(a.sum() - 1) > 1e-9:
            raise ParameterError("amplitudes", "amplitudes summing to 1", float(a.sum()))
        # merge coincident impulses (a convolution of equal-time parts)
        keep = np.concatenate(([True], np.diff(t) > 1e-12 * max(1.0, float(t[-1]))))
        idx = np.cumsum(keep) - 1
        a = np.bincount(idx, weights=a).astype(float)
        t = t[keep]
        t = t - t[0]
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "amplitudes", a)
        object.__setattr__(self, "modes", np.atleast_1d(np.asarray(self.modes, dtype=float)))
        object.__setattr__(self, "zetas", np.atleast_1d(np.asarray(self.zetas, dtype=float)))

    # ------------------------------------------------------------------ designs
    @classmethod
    def zv(cls, omega: float, zeta: float = 0.0) -> Shaper:
        """Zero-vibration shaper: ``1/(1+K), K/(1+K)`` at ``0, pi/omega_d``,
        ``K = exp(-zeta pi / sqrt(1 - zeta^2))``."""
        w, z = _omega(omega), damping_ratio(zeta)
        k = _k(z)
        td = np.pi / (w * np.sqrt(1 - z * z))
        return cls(np.array([0.0, td]), np.array([1, k]) / (1 + k), "zv", [w], [z])

    @classmethod
    def zvd(cls, omega: float, zeta: float = 0.0, derivatives: int = 1) -> Shaper:
        """Zero vibration and derivative: binomial amplitudes ``(1 + K)^-(d+1)`` times
        ``C(d+1, i) K^i`` at ``i pi / omega_d`` (``derivatives = d``; 1 is ZVD, 2 ZVDD)."""
        w, z = _omega(omega), damping_ratio(zeta)
        d = v.positive_int("derivatives", derivatives)
        if d > MAX_DERIVATIVES:
            raise ParameterError("derivatives", f"an integer from 1 to {MAX_DERIVATIVES}", d)
        k = _k(z)
        from math import comb

        i = np.arange(d + 2)
        a = np.array([comb(d + 1, int(j)) * k**j for j in i]) / (1 + k) ** (d + 1)
        td = np.pi / (w * np.sqrt(1 - z * z))
        kind = "zvd" if d == 1 else "zv" + "d" * d
        return cls(i * td, a, kind, [w], [z])

    @classmethod
    def ei(cls, omega: float, zeta: float = 0.0, tolerance: float = 0.05, humps: int = 1) -> Shaper:
        """Extra-insensitive shaper: residual vibration ``tolerance`` (a fraction) at
        ``omega`` (one hump) or at two humps around it (``humps=2``), zero at frequencies
        around them. Undamped one- and two-hump designs are the closed forms (Singhose et al.
        1994); damped ones are solved numerically from the undamped start."""
        from ._ei import ei_design

        w, z = _omega(omega), damping_ratio(zeta)
        tol = v.positive_scalar("tolerance", tolerance)
        if not tol < 0.5:
            raise ParameterError("tolerance", "a fraction in (0, 0.5)", tolerance)
        if humps not in (1, 2):
            raise ParameterError("humps", "1 or 2", humps)
        t, a = ei_design(w, z, tol, humps)
        return cls(t, a, "ei" if humps == 1 else "ei2", [w], [z])

    @classmethod
    def for_chain(
        cls,
        chain: Chain,
        kind: str = "zvd",
        modes: Any = None,
        damping: Damping | None = None,
        threshold: float = 0.01,
        tolerance: float = 0.05,
        excitation: Excitation | None = None,
        simultaneous: bool = False,
    ) -> Shaper:
        """A multi-mode shaper for ``chain``: one ``kind`` shaper per mode, convolved (or,
        with ``simultaneous`` and ``kind`` "zv", "zvd" or "zvdd", the shortest shaper
        cancelling them all at once, :meth:`simultaneous`).

        ``modes``: indices (0 = lowest) of the modes to cancel; default every mode whose
        share of the payload's residual sway after a step in cart acceleration exceeds
        ``threshold`` (see :func:`pendula.motion.participation`), or, given the move
        ``excitation`` to be shaped, its share of that move's residual sway. With
        ``damping`` the design uses each mode's damped pole (:func:`pendula.pole_zero_map`).

        >>> from pendula import Chain
        >>> c = Chain(masses=[10.0, 5.0, 5.0], lengths=[2.0, 1.0, 1.0], payload=100.0)
        >>> Shaper.for_chain(c).modes.size            # the step's sway: mode 1 only
        1
        >>> from pendula.time.excitations import PointToPoint
        >>> Shaper.for_chain(c, excitation=PointToPoint(2.0, 0.5, 0.5)).modes.size
        2
        """
        from .chain_shapers import shaper_for_chain

        return shaper_for_chain(
            cls, chain, kind, modes, damping, threshold, tolerance, excitation, simultaneous
        )

    @classmethod
    def single(cls, kind: str, omega: float, zeta: float = 0.0, tolerance: float = 0.05) -> Shaper:
        """The one-mode shaper named ``kind`` ("zv", "zvd", "zvdd", "ei", "ei2")."""
        if kind == "zv":
            return cls.zv(omega, zeta)
        if kind in ("zvd", "zvdd"):
            return cls.zvd(omega, zeta, derivatives=len(kind) - 2)
        if kind in ("ei", "ei2"):
            return cls.ei(omega, zeta, tolerance, humps=1 if kind == "ei" else 2)
        raise ParameterError("kind", "one of zv, zvd, zvdd, ei, ei2", kind)

    @classmethod
    def simultaneous(
        cls,
        omegas: ArrayLike,
        zetas: ArrayLike | float = 0.0,
        derivatives: int = 0,
        grid: int = 200,
    ) -> Shaper:
        """The shortest positive shaper on a ``grid`` of equal steps cancelling every mode
        ``(omegas, zetas)`` at once (``derivatives = 1``: with zero slopes, ZVD-like),
        solved as a linear program; never longer than the convolved shaper (up to the
        grid), often much shorter for well-separated modes."""
        from ._simultaneous import simultaneous_design

        w = v.positive_array("omegas", np.atleast_1d(omegas))
        w = np.array([_omega(x, f"omegas[{i}]") for i, x in enumerate(w)])
        try:
            zz = np.broadcast_to(np.asarray(zetas, dtype=float), w.shape)
        except (TypeError, ValueError):
            raise ParameterError("zetas", f"a ratio or {w.size} ratios in [0, 1)", zetas) from None
        z = np.array([damping_ratio(x) for x in zz])
        d = v.positive_int("derivatives", derivatives, minimum=0)
        if d > MAX_DERIVATIVES:
            raise ParameterError("derivatives", f"an integer from 0 to {MAX_DERIVATIVES}", d)
        g = v.positive_int("grid", grid, minimum=8)
        kind = "zv" if d == 0 else "zv" + "d" * d
        rows = 1 + 2 * w.size * (d + 1)  # the linear program's equality constraints
        if g + 1 < rows:
            raise ParameterError(
                "grid", f">= {rows - 1} for {w.size} modes (a positive shaper needs at least "
                f"as many impulses as conditions, 1 + 2 x modes x (derivatives + 1))", g,
            )  # fmt: skip
        if rows * (g + 1) > MAX_LP_ENTRIES:
            raise TooLargeError(
                f"omegas, grid: the linear program would have {rows} x {g + 1} entries, above "
                f"{MAX_LP_ENTRIES:.0e}; cancel fewer modes or use a coarser grid"
            )
        # the convolved shaper's duration (the sum of its factors'): long enough
        one = [cls.zvd(wi, zi, d) if d else cls.zv(wi, zi) for wi, zi in zip(w, z, strict=True)]
        t, a = simultaneous_design(w, z, d, 1.001 * sum(s.duration for s in one), g)
        return cls(t, a, f"simultaneous {kind}", w, z)

    def convolve(self, other: Shaper) -> Shaper:
        """The convolution of two shapers (cancels the modes of both)."""
        check_impulses(float(self.times.size) * other.times.size, "convolve")
        t = (self.times[:, None] + other.times[None, :]).ravel()
        a = (self.amplitudes[:, None] * other.amplitudes[None, :]).ravel()
        return Shaper(
            t,
            a,
            f"{self.kind}*{other.kind}",
            np.concatenate((self.modes, other.modes)),
            np.concatenate((self.zetas, other.zetas)),
        )

    __mul__ = convolve

    # ------------------------------------------------------------------ use
    @property
    def duration(self) -> float:
        """Time of the last impulse, s: how much the shaper lengthens a move."""
        return float(self.times[-1])

    def residual_vibration(self, omega: ArrayLike, zeta: float = 0.0) -> Array:
        """The percentage residual vibration V (a fraction: 1 is the unshaped command's) of
        a mode at ``omega`` (rad/s, any shape) with damping ratio ``zeta``."""
        w = v.finite_array("omega", omega).reshape(np.shape(omega))
        if np.any(w < 0):
            raise ParameterError("omega", "frequencies >= 0 (rad/s)", float(w.min()))
        z = damping_ratio(zeta)
        c, s, _ = _cs(self.times, self.amplitudes, w, z)
        return np.asarray(np.hypot(c, s), dtype=float)

    def sensitivity(
        self, omega: float | None = None, span: float = 0.5, num: int = 401, zeta: float = 0.0
    ) -> tuple[Array, Array]:
        """Insensitivity curve: ``(omega / omega_design, V)`` over ``1 +- span``."""
        w0 = float(self.modes[0]) if omega is None else _omega(omega)
        r = np.linspace(max(0.0, 1 - span), 1 + span, v.positive_int("num", num))
        return r, self.residual_vibration(r * w0, zeta)

    def apply(self, excitation: Excitation) -> ShapedExcitation:
        """The shaped excitation: the sum of copies of ``excitation`` delayed by
        ``times`` and scaled by ``amplitudes``."""
        from .shaped import ShapedExcitation

        return ShapedExcitation(excitation, self)

    def __repr__(self) -> str:
        return (
            f"Shaper({self.kind}, {self.times.size} impulses, duration {self.duration:.4g} s, "
            f"modes {np.round(self.modes, 4).tolist()} rad/s)"
        )

    def to_xarray(self) -> Any:
        import xarray as xr

        return xr.Dataset(
            {"amplitude": ("impulse", self.amplitudes, {"units": "1"})},
            coords={"time": ("impulse", self.times, {"units": "s"})},
            attrs={"kind": self.kind, "modes_rad_s": self.modes, "zetas": self.zetas},
        )

    def plot(self, ax: Any = None, *, chain: Chain | None = None, span: float = 0.6) -> Any:
        """Impulses and the residual-vibration curve (with ``chain``'s modes and gaps
        marked). Returns the figure."""
        from ..plotting.motion import plot_shaper

        return plot_shaper(self, ax=ax, chain=chain, span=span)
