"""Nonlinear Bloch waves of the infinite periodic chain: amplitude-dependent dispersion.

The infinite chain is the paper's large-payload lattice made exact: beads ``m_i`` on rigid
rods ``l_i`` repeating with the cell, every rod under the same static tension ``T0``
(default ``g m_payload``), the beads' weight neglected against it; finite angles and the
rods' dynamic tensions are kept. A Bloch wave of wavenumber ``k`` per cell has each cell
moving as the one above it delayed by ``k / omega``: harmonic balance on one cell
(:mod:`pendula.nonlinear._bloch_hb`) gives its frequency at each amplitude, and
:func:`weak_bloch_dispersion` the weakly nonlinear result ``omega = omega_0(k) + c(k) A^2``
(Lindstedt-Poincare, derived in docs/nonlinear.md).

The amplitude ``A`` is that of the fundamental of the angle of the rod that swings most in
the linear Bloch mode, rad. The wavenumber is in (0, pi): at ``2k = 0 mod 2 pi`` the rods'
shortening makes the whole chain heave in phase, which an infinite chain cannot (``c``
grows as ``(pi - k)^-2`` at the zone edge, ``k^-2`` at its centre on an optical branch);
the gap edges against amplitude are therefore the extrema over ``k`` of the branches
(:func:`bloch_gap_edges`).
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
from ._bloch_cell import Cell, cell_of, check_wavenumbers, frequency_shift, linear_bloch, slopes
from ._bloch_hb import BlochSystem
from .newton import NoConvergence

__all__ = [
    "WeakBlochDispersion",
    "weak_bloch_dispersion",
    "NonlinearDispersion",
    "nonlinear_dispersion",
    "BlochGapEdges",
    "bloch_gap_edges",
]

Array = NDArray[np.float64]


def _check_branch(cell: Cell, branch: Any) -> int:
    b = v.positive_int("branch", branch)
    if b > cell.n:
        raise ParameterError("branch", f"an integer from 1 to {cell.n} (the cell's links)", b)
    return b


def _check_amplitudes(amplitudes: Any) -> Array:
    amps = np.sort(np.atleast_1d(v.positive_array("amplitudes", amplitudes)))
    if amps[-1] >= 1.0:
        raise ParameterError("amplitudes", "angles in (0, 1) rad", float(amps[-1]))
    return amps


# ---------------------------------------------------------------------- weakly nonlinear
@dataclass(frozen=True, repr=False)
class WeakBlochDispersion(Result):
    """The weakly nonlinear dispersion ``omega = omega_0(k) + c(k) A^2`` of one branch.

    Attributes
    ----------
    wavenumbers : ndarray
        ``k``, rad per cell.
    linear_omega : ndarray
        ``omega_0(k)``, the linear Bloch frequency, rad/s.
    shift : ndarray
        ``c(k)``, rad/s per rad^2 (negative: the wave softens).
    branch : int
    tension : float
        ``T0``, N.
    omega0 : float
        The Omega unit, rad/s.
    """

    wavenumbers: Array
    linear_omega: Array
    shift: Array
    branch: int
    tension: float
    omega0: float

    @property
    def relative_shift(self) -> Array:
        """``c / omega_0``, per rad^2."""
        return self.shift / self.linear_omega

    def omega(self, amplitude: float) -> Array:
        """``omega_0 + c A^2`` at one amplitude, rad/s."""
        return self.linear_omega + self.shift * float(amplitude) ** 2

    def __repr__(self) -> str:
        return (f"WeakBlochDispersion(branch {self.branch}, {self.wavenumbers.size} wavenumbers, "
                f"c/omega_0 {np.min(self.relative_shift):.4g}..{np.max(self.relative_shift):.4g}"
                " per rad^2)")  # fmt: skip

    def to_xarray(self) -> Any:
        import xarray as xr

        return xr.Dataset(
            {"linear_omega": ("k", self.linear_omega, {"units": "rad/s"}),
             "shift": ("k", self.shift, {"units": "rad/s/rad^2"})},
            coords={"k": ("k", self.wavenumbers, {"units": "rad/cell"})},
            attrs={"branch": self.branch, "tension": self.tension, "omega0": self.omega0},
        )  # fmt: skip

    def plot(self, ax: Any = None) -> Any:
        """``c(k) / omega_0(k)`` against ``k``. Returns the figure."""
        from ..plotting.bloch import plot_weak_bloch

        return plot_weak_bloch(self, ax=ax)


def weak_bloch_dispersion(
    chain: Any, wavenumbers: ArrayLike, branch: int = 1, tension: float | None = None
) -> WeakBlochDispersion:
    """The Lindstedt-Poincare frequency shift ``c(k)`` of the Bloch waves of ``branch``.

    Parameters
    ----------
    chain : Chain
        A point-mass chain whose masses and lengths repeat; its smallest cell is used.
    wavenumbers : array_like
        ``k`` in (0, pi), rad per cell.
    branch : int
        1 = lowest (acoustic).
    tension : float, optional
        The rods' static tension ``T0``, N (default ``g m_payload``).

    Examples
    --------
    A monatomic chain: ``c = omega_0 (3 - sec^2(k/2)) / 16`` (docs/nonlinear.md).

    >>> import numpy as np
    >>> from pendula import Chain
    >>> w = weak_bloch_dispersion(Chain.uniform(4, payload=1e3), [1.0])
    >>> bool(np.isclose(w.relative_shift[0], (3 - 1 / np.cos(0.5) ** 2) / 16, rtol=1e-12))
    True
    """
    cell = cell_of(chain, tension)
    b = _check_branch(cell, branch)
    k = check_wavenumbers(wavenumbers)
    res = np.array([frequency_shift(cell, float(kk), b)[:2] for kk in k])
    return WeakBlochDispersion(wavenumbers=k, linear_omega=res[:, 0], shift=res[:, 1],
                               branch=b, tension=cell.T0, omega0=cell.omega0)  # fmt: skip


# ---------------------------------------------------------------------- harmonic balance
@dataclass
class _Wave:
    omega: float
    min_tension: float  # smallest T / T0 over the period and the cell's rods
    z: Array
    tail: float = 0.0  # the top two harmonics' size relative to the largest coefficient


def _measure(s: BlochSystem, z: Array, omega: float) -> _Wave:
    phi, tau = s.split(z)
    T = 1.0 + (tau @ s.basis.E.T) / s.cell.T0
    tail = max(float(np.max(np.abs(q[:, -4:])) / max(float(np.max(np.abs(q))), 1e-300))
               for q in (phi, tau))  # fmt: skip
    return _Wave(float(omega), float(np.min(T)), z, tail)


def _continue(
    s: BlochSystem, k: float, branch: int, amps: Array, guess: _Wave | None = None
) -> list[_Wave]:
    """Waves at every amplitude of ``amps`` (increasing): Newton from ``guess`` (a wave at
    ``amps[0]`` of a nearby ``k``) if given and it converges, else by continuation in
    amplitude from the linear mode."""
    w0, U = linear_bloch(s.cell, k, branch)
    sig = slopes(s.cell, k, U)
    ref = int(np.argmax(np.abs(sig)))
    z = omega = None
    a_prev = float(amps[0])
    if guess is not None:
        try:
            z, omega = s.solve(guess.z, guess.omega, a_prev, ref)
        except NoConvergence:
            z = None
    if z is None:
        a_prev = min(float(amps[0]), 1e-6)
        z, omega = s.solve(s.linear_guess(U, sig, ref, a_prev), w0, a_prev, ref)
    assert omega is not None
    out = []
    for target in amps:
        done, ratio = a_prev, 4.0
        while done < target:
            nxt = min(done * ratio, target)
            try:
                z2, w2 = s.solve(z * (nxt / done), omega, nxt, ref)
            except NoConvergence:
                ratio = float(np.sqrt(ratio))
                if ratio < 1.0 + 1e-4:
                    raise NoConvergence(
                        f"no Bloch wave at k = {k:.6g} and amplitude {target:.3g} rad "
                        "(the branch from the linear mode does not reach it)"
                    ) from None
                continue
            z, omega, done = z2, w2, nxt
        a_prev = target
        out.append(_measure(s, z, omega))
    return out


@dataclass(frozen=True, repr=False)
class NonlinearDispersion(Result):
    """Frequencies of the Bloch waves of one branch against wavenumber and amplitude.

    Attributes
    ----------
    wavenumbers : ndarray (nk,)
        ``k``, rad per cell.
    amplitudes : ndarray (na,)
        Fundamental amplitude of the most swinging rod's angle, rad.
    omega : ndarray (na, nk)
        Harmonic-balance frequency, rad/s.
    frequencies : ndarray (na, nk)
        The same in ``unit``.
    unit : str
    linear_omega : ndarray (nk,)
        Linear Bloch frequency, rad/s.
    shift : ndarray (nk,)
        The weakly nonlinear coefficient ``c(k)``, rad/s per rad^2.
    min_tension : ndarray (na, nk)
        Smallest rod tension over the period, over ``T0`` (at or below 0 the rods would go
        slack: the rigid-rod model ends there).
    branch, harmonics : int
    tension, omega0 : float
        ``T0`` (N) and the Omega unit (rad/s).
    """

    wavenumbers: Array
    amplitudes: Array
    omega: Array
    frequencies: Array
    unit: str
    linear_omega: Array
    shift: Array
    min_tension: Array
    branch: int
    harmonics: int
    tension: float
    omega0: float

    def __repr__(self) -> str:
        rel = self.omega[-1] / self.linear_omega - 1
        return (f"NonlinearDispersion(branch {self.branch}, {self.wavenumbers.size} wavenumbers, "
                f"{self.amplitudes.size} amplitudes up to {self.amplitudes[-1]:.3g} rad: "
                f"omega/omega_0 - 1 in {rel.min():.3g}..{rel.max():.3g})")  # fmt: skip

    def to_xarray(self) -> Any:
        import xarray as xr

        dims = ("amplitude", "k")
        return xr.Dataset(
            {"omega": (dims, self.omega, {"units": "rad/s"}),
             "frequency": (dims, self.frequencies, {"units": self.unit}),
             "min_tension": (dims, self.min_tension, {"units": "T0"}),
             "linear_omega": ("k", self.linear_omega, {"units": "rad/s"}),
             "shift": ("k", self.shift, {"units": "rad/s/rad^2"})},
            coords={"amplitude": ("amplitude", self.amplitudes, {"units": "rad"}),
                    "k": ("k", self.wavenumbers, {"units": "rad/cell"})},
            attrs={"branch": self.branch, "harmonics": self.harmonics,
                   "tension": self.tension, "omega0": self.omega0},
        )  # fmt: skip

    def plot(self, ax: Any = None) -> Any:
        """Frequency against ``k``, one line per amplitude, the linear branch dashed."""
        from ..plotting.bloch import plot_nonlinear_dispersion

        return plot_nonlinear_dispersion(self, ax=ax)


def _check_common(chain: Any, branch: Any, harmonics: Any, unit: str, tension: Any
                  ) -> tuple[Cell, int, int, str]:  # fmt: skip
    from ._setup import check_harmonics

    cell = cell_of(chain, tension)
    return cell, _check_branch(cell, branch), check_harmonics(harmonics), check_unit(unit)


def nonlinear_dispersion(
    chain: Any,
    wavenumbers: ArrayLike,
    amplitudes: ArrayLike,
    branch: int = 1,
    harmonics: int = 9,
    unit: str = "rad/s",
    tension: float | None = None,
) -> NonlinearDispersion:
    """Amplitude-dependent dispersion of the infinite chain by harmonic balance on one cell.

    Parameters
    ----------
    chain : Chain
        A point-mass chain whose masses and lengths repeat; its smallest cell is used.
    wavenumbers : array_like
        ``k`` in (0, pi), rad per cell.
    amplitudes : array_like
        Fundamental amplitudes of the most swinging rod's angle, rad, in (0, 1).
    branch : int
        1 = lowest (acoustic).
    harmonics : int
        Harmonics of the balance, 1..60.
    unit : {"rad/s", "hz", "Omega"}
    tension : float, optional
        The rods' static tension ``T0``, N (default ``g m_payload``).

    Examples
    --------
    Long waves on a monatomic chain harden as the inextensible string's, ``1 + A^2 / 8``:

    >>> from pendula import Chain
    >>> d = nonlinear_dispersion(Chain.uniform(4, payload=1e3), [0.05], [0.2], harmonics=5)
    >>> round(float(d.omega[0, 0] / d.linear_omega[0] - 1), 4), round(0.2**2 / 8, 4)
    (0.005, 0.005)
    """
    cell, b, H, unit = _check_common(chain, branch, harmonics, unit, tension)
    k = check_wavenumbers(wavenumbers)
    amps = _check_amplitudes(amplitudes)
    om = np.empty((amps.size, k.size))
    tmin = np.empty_like(om)
    lin, c = np.empty(k.size), np.empty(k.size)
    for j, kk in enumerate(k):
        lin[j], c[j], _ = frequency_shift(cell, float(kk), b)
        waves = _continue(BlochSystem(cell, float(kk), H), float(kk), b, amps)
        om[:, j] = [w.omega for w in waves]
        tmin[:, j] = [w.min_tension for w in waves]
    return NonlinearDispersion(
        wavenumbers=k, amplitudes=amps, omega=om, frequencies=from_rad_s(om, unit, cell.omega0),
        unit=unit, linear_omega=lin, shift=c, min_tension=tmin, branch=b, harmonics=H,
        tension=cell.T0, omega0=cell.omega0,
    )  # fmt: skip


# ---------------------------------------------------------------------- gap edges
@dataclass(frozen=True, repr=False)
class BlochGapEdges(Result):
    """The lower edge of a Bloch gap against amplitude: the largest frequency over ``k`` of
    the branch below it.

    The branch above has no smallest frequency near the zone's end at finite amplitude:
    it softens as ``-C' A^2 / d^2`` (``d`` the distance in ``k`` to the zone's end) while it
    rises only as ``alpha' d^2``, so it falls into the gap until its waves go slack, and
    every harmonic added resolves waves further in (docs/nonlinear.md has the numbers). Its
    linear edge is reported as ``linear[1]``.

    Attributes
    ----------
    amplitudes : ndarray
        Fundamental amplitude of the most swinging rod's angle, rad.
    lower : ndarray
        The branch below's largest frequency over ``k``, rad/s.
    lower_k : ndarray
        Where it is, rad per cell.
    frequencies : ndarray
        ``lower`` in ``unit``.
    linear : tuple of float
        The linear gap's edges, rad/s.
    lower_slope : float
        The weakly nonlinear prediction ``d(lower)/dA = -2 sqrt(alpha C)`` at ``A -> 0``,
        rad/s per rad (``omega_0 = omega_e - alpha d^2``, ``c = -C / d^2``).
    unit : str
    gap, harmonics : int
    tension, omega0 : float
        ``T0`` (N) and the Omega unit (rad/s).
    """

    amplitudes: Array
    lower: Array
    lower_k: Array
    frequencies: Array
    linear: tuple[float, float]
    lower_slope: float
    unit: str
    gap: int
    harmonics: int
    tension: float
    omega0: float

    def __repr__(self) -> str:
        return (f"BlochGapEdges(gap {self.gap}, {self.amplitudes.size} amplitudes up to "
                f"{self.amplitudes[-1]:.3g} rad: lower edge {self.lower[0] / self.omega0:.6g}.."
                f"{self.lower[-1] / self.omega0:.6g} Omega, linear "
                f"{self.linear[0] / self.omega0:.6g})")  # fmt: skip

    def to_xarray(self) -> Any:
        import xarray as xr

        d = "amplitude"
        return xr.Dataset(
            {"lower": (d, self.lower, {"units": "rad/s"}),
             "lower_k": (d, self.lower_k, {"units": "rad/cell"})},
            coords={d: (d, self.amplitudes, {"units": "rad"})},
            attrs={"gap": self.gap, "linear_lower": self.linear[0],
                   "linear_upper": self.linear[1], "lower_slope": self.lower_slope,
                   "harmonics": self.harmonics, "tension": self.tension, "omega0": self.omega0},
        )  # fmt: skip

    def plot(self, ax: Any = None) -> Any:
        """The lower edge against amplitude with its weakly nonlinear line. Returns the
        figure."""
        from ..plotting.bloch import plot_bloch_gap_edges

        return plot_bloch_gap_edges(self, ax=ax)


def _edge_k(cell: Cell, branch: int, top: bool) -> float:
    """Where over ``k`` (0 or pi) the branch's linear frequency is largest (``top``) or
    smallest: a beaded string's branches are monotonic between the two."""
    w_lo = linear_bloch(cell, 1e-3, branch)[0]
    w_hi = linear_bloch(cell, np.pi - 1e-3, branch)[0]
    return np.pi if (w_hi > w_lo) == top else 0.0


def _k_at(k_e: float, d: float) -> float:
    """The wavenumber at distance ``d`` inside the zone from its end ``k_e``."""
    return k_e - d if k_e > 0 else d


def _zone_edge_constants(cell: Cell, branch: int, k_e: float) -> tuple[float, float, float]:
    """``(omega_e, alpha, C)`` of a branch at its end ``k_e`` (0 or pi) of the zone:
    ``omega_0 ~ omega_e - alpha d^2`` and ``c ~ -C / d^2`` (``d = |k - k_e|``), from two
    small ``d`` (Richardson: the next terms are ``O(d^2)`` relative)."""
    w_e = linear_bloch(cell, k_e, branch)[0]
    d1, d2 = 2e-3, 1e-3
    vals = []
    for d in (d1, d2):
        w0, c, _ = frequency_shift(cell, _k_at(k_e, d), branch)
        vals.append(((w_e - w0) / d**2, -c * d**2))
    alpha = (4 * vals[1][0] - vals[0][0]) / 3
    C = (4 * vals[1][1] - vals[0][1]) / 3
    return w_e, float(alpha), float(C)


def _edge_search(
    cell: Cell, branch: int, H: int, amp: float, sign: float, k_e: float
) -> tuple[float, float, bool]:
    """The largest (``sign`` +1) or smallest (-1) frequency of ``branch`` over the taut
    waves near the zone's end ``k_e`` at amplitude ``amp``: ``(omega, k, limited)``,
    ``limited`` when it is still rising (falling) where the waves cease: the rods go slack
    or the branch from the linear mode no longer reaches ``amp``.

    It marches towards ``k_e`` from four times the distance where the weakly nonlinear
    shift ``-C A^2 / d^2`` equals the linear ``alpha d^2`` (each wave started from the
    previous one), then refines the extremum (bounded Brent to 1e-5 in log d: the frequency
    is flat there, its error ~ 1e-10 relative) or the limit (bisection).
    """
    from scipy.optimize import minimize_scalar

    _, alpha, C = _zone_edge_constants(cell, branch, k_e)
    d0 = min(1.0, 4.0 * (abs(C) * amp**2 / max(abs(alpha), 1e-300)) ** 0.25)
    nearest: list[_Wave] = []  # the last wave solved: the next one's start

    def wave(logd: float) -> _Wave:
        k = _k_at(k_e, float(np.exp(logd)))
        try:
            w = _continue(BlochSystem(cell, k, H), k, branch, np.array([amp]),
                          nearest[-1] if nearest else None)[0]  # fmt: skip
        except NoConvergence:
            return _Wave(np.nan, -np.inf, np.zeros(0))
        nearest.append(w)
        return w

    def ok(w: _Wave) -> bool:
        return bool(np.isfinite(w.omega) and w.min_tension > 0)

    step = np.log(1.4)
    g = [float(np.log(d0))]
    w = [wave(g[0])]
    if not ok(w[0]):
        raise NoConvergence(f"no taut Bloch wave of branch {branch} at {amp:.3g} rad near the "
                            "zone's end: the amplitude is too large")  # fmt: skip
    while g[-1] > np.log(1e-9):
        g.append(g[-1] - step)
        w.append(wave(g[-1]))
        if not ok(w[-1]):  # the waves cease between the last two: bisect for the limit
            lo, hi = g[-2], g[-1]
            best = w[-2]
            for _ in range(14):
                mid = 0.5 * (lo + hi)
                wm = wave(mid)
                if ok(wm):
                    lo, best = mid, wm
                else:
                    hi = mid
            return best.omega, _k_at(k_e, float(np.exp(lo))), True
        if sign * w[-1].omega < sign * w[-2].omega:  # passed the extremum
            break
    if len(g) < 3:  # the extremum is beyond the start: no bracket from below
        return w[0].omega, _k_at(k_e, float(np.exp(g[0]))), False
    opt = minimize_scalar(lambda x: -sign * wave(x).omega, bounds=(g[-1], g[-3]),
                          method="bounded", options={"xatol": 1e-5})  # fmt: skip
    x = float(opt.x)
    return float(-sign * opt.fun), _k_at(k_e, float(np.exp(x))), False


def bloch_gap_edges(
    chain: Any,
    amplitudes: ArrayLike,
    gap: int = 1,
    harmonics: int = 9,
    unit: str = "rad/s",
    tension: float | None = None,
) -> BlochGapEdges:
    """The lower edge of the infinite chain's Bloch gap number ``gap`` against amplitude.

    The edge is the largest frequency of branch ``gap`` over ``k``. It lies near the end of
    the zone where the linear gap opens (``k = pi`` for odd gaps of a beaded string, 0 for
    even ones), where the waves soften without bound (:func:`weak_bloch_dispersion`): at
    small amplitude it moves linearly, ``-2 sqrt(alpha C) A`` (:attr:`BlochGapEdges.lower_slope`).
    The branch above has no edge at finite amplitude (see :class:`BlochGapEdges`).

    Parameters
    ----------
    chain : Chain
        A point-mass chain whose masses and lengths repeat (a cell of 2 links or more).
    amplitudes : array_like
        Fundamental amplitudes of the most swinging rod's angle, rad, in (0, 1).
    gap : int
        1 = the lowest gap (between branches 1 and 2).
    harmonics : int
    unit : {"rad/s", "hz", "Omega"}
    tension : float, optional
        ``T0``, N (default ``g m_payload``).

    Examples
    --------
    >>> from pendula import Chain
    >>> e = bloch_gap_edges(Chain.from_ratios(8, mu=0.25, rho=1e3), [1e-3], harmonics=5,
    ...                     unit="Omega")
    >>> round(float(e.frequencies[0]), 5), round(e.linear[0] / e.omega0, 5)
    (1.41357, 1.41421)
    """
    cell, _, H, unit = _check_common(chain, 1, harmonics, unit, tension)
    g = v.positive_int("gap", gap)
    if g >= cell.n:
        raise ParameterError("gap", f"an integer from 1 to {cell.n - 1} (the cell's gaps)", g)
    amps = _check_amplitudes(amplitudes)
    k_e = _edge_k(cell, g, top=True)
    lo = [_edge_search(cell, g, H, float(a), +1.0, k_e) for a in amps]
    lower = np.array([x[0] for x in lo])
    w_e, alpha, C = _zone_edge_constants(cell, g, k_e)
    lin = (w_e, linear_bloch(cell, k_e, g + 1)[0])
    return BlochGapEdges(
        amplitudes=amps, lower=lower, lower_k=np.array([x[1] for x in lo]),
        frequencies=from_rad_s(lower, unit, cell.omega0),
        linear=(float(lin[0]), float(lin[1])), lower_slope=-2.0 * float(np.sqrt(alpha * C)),
        unit=unit, gap=g, harmonics=H, tension=cell.T0, omega0=cell.omega0,
    )  # fmt: skip
