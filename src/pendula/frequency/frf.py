"""Frequency response of any chain to the cart's motion, O(n) per frequency, exact at any depth.

The chain is solved as the beaded string it is (masses ``m_i``, springs ``k_i = g S_i /
l_i``), eliminating from the payload up (:mod:`pendula.frequency._string`): the ratios
``X_i / X_{i-1}`` and their complements ``1 - X_i / X_{i-1}`` each come from their own
recursion, so that every output is formed without subtraction, for any masses, lengths and
payload. One elimination per frequency (tridiagonal for no damping, drag and Rayleigh
damping, pentadiagonal with joint dampers; modal superposition for a modal damping ratio),
frequencies in parallel. Outputs per mass ``i``:

==================  ==============================================================
``"angle"``         phi_i (rad)
``"offset"``        u_i = sum_{j<=i} l_j phi_j, horizontal offset from the cart (m)
``"position"``      X_i = x - u_i, absolute horizontal position (m)
``"acceleration"``  X_i'' / x'', the ratio of the mass's to the cart's horizontal
                    acceleration (the paper's experiment); the same for either input.
==================  ==============================================================

each per unit cart ``"displacement"`` (default) or ``"acceleration"``.

Accuracy, worst relative error of every output and input against 60-110-digit references
(``tests/test_frf_exact.py``; random chains of 1-6 links with masses 1e+-6, lengths 1e+-3,
payloads 0 or up to 1e15 times the largest mass, frequencies between modes):

- undamped, Rayleigh (alpha and beta), drag: 1e-14; down to -670 dB (case II, n = 101,
  in the gap) 1e-14;
- joint dampers with drag: 1e-10 (1e-11 on case II, n = 41, in the gap at -300 dB);
- alpha with joints: 4e-7 over that range, 1e-13 for masses 1e+-2; alpha with drag:
  3e-2 (angles) over that range, 1e-11 for masses 1e+-2 (two paths to the cart subtract);
- modal damping (shapes from the twisted factorisation at each eigenvalue): 3e-9 on the
  random chains, as accurate as ``modes()`` (1e-7 where its eigenvalues are); 4e-10 on
  case II, n = 41, in the gap and above the top band, where the modal sum cancels.

Exactly at an undamped natural frequency the response is infinite (flagged in
:attr:`FrequencyResponse.resonant`), never NaN. At zero frequency per unit acceleration the
static limit (every link tilted by x''/g) is returned; with drag there is none (inf).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.errors import ParameterError
from ..core.results import Result
from ..core.units import check_memory, check_unit, from_rad_s, to_rad_s
from ..model.damping import Damping, as_damping
from ._kernels import frf_tridiagonal
from .isolation import IsolationBand, isolation_bands
from .response import string_response

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = [
    "FrequencyResponse",
    "frequency_response",
    "parse_masses",
    "OUTPUTS",
    "INPUTS",
    "response_per_acceleration",
]

#: Highest frequency a response is computed at, rad/s (w^2 stays far inside the float range).
MAX_OMEGA = 1e100

Output = Literal["angle", "offset", "position", "acceleration"]
OUTPUTS = ("angle", "offset", "position", "acceleration")
INPUTS = ("displacement", "acceleration")

_UNITS = {
    ("angle", "displacement"): "rad/m",
    ("angle", "acceleration"): "rad s^2/m",
    ("offset", "displacement"): "m/m",
    ("offset", "acceleration"): "s^2",
    ("position", "displacement"): "m/m",
    ("position", "acceleration"): "s^2",
    ("acceleration", "displacement"): "1",
    ("acceleration", "acceleration"): "1",
}

ProgressFn = Callable[[int, int], None]


def parse_masses(spec: Any, n: int) -> NDArray[np.int64]:
    """Mass numbers (1-based, 1 = top) from ``"payload"``, ``"all"``, an int or a list."""
    if isinstance(spec, str):
        key = spec.strip().lower()
        if key in ("payload", "end", "last"):
            return np.array([n])
        if key == "all":
            return np.arange(1, n + 1)
        try:
            spec = [int(s) for s in key.replace(" ", "").split(",") if s]
        except ValueError:
            raise ParameterError(
                "masses", "'payload', 'all', or mass numbers such as '8,10,12'", spec
            ) from None
    arr = np.atleast_1d(np.asarray(spec))
    if arr.size == 0 or arr.dtype.kind not in "iu" or arr.ndim != 1:
        raise ParameterError("masses", f"mass numbers from 1 to {n}", spec)
    if (arr < 1).any() or (arr > n).any():
        raise ParameterError("masses", f"mass numbers from 1 to {n} (1 = top)", spec)
    return np.asarray(arr, dtype=np.int64)


def response_per_acceleration(
    chain: Chain,
    omegas: NDArray[np.float64],
    idx: NDArray[np.int64],
    damping: Damping | dict[str, Any] | None = None,
    equivalent: bool = False,
    progress: ProgressFn | None = None,
    chunk: int = 256,
) -> tuple[NDArray[np.complex128], NDArray[np.complex128]]:
    """Angles and offsets per unit cart acceleration at masses ``idx`` (0-based, ascending),
    two complex arrays of shape (frequency, len(idx)); infinite at an undamped resonance and,
    with drag, at zero frequency."""
    d = as_damping(damping)
    out = _responses(chain, omegas, idx, d, equivalent, progress, ("angle", "offset"), chunk)
    return out["angle"], out["offset"]


def _responses(
    chain: Chain,
    omegas: NDArray[np.float64],
    idx: NDArray[np.int64],
    d: Damping,
    equivalent: bool,
    progress: ProgressFn | None,
    keys: tuple[str, ...],
    chunk: int = 256,
) -> dict[str, Any]:
    """The outputs named in ``keys``: per unit cart acceleration (angle, offset, position)
    or per unit displacement (``*_x``), plus ``resonant``. Only those are formed."""
    if equivalent and not d.is_zero:
        raise ParameterError("damping", "None for the equivalent (large-payload) system")
    if equivalent and chain.is_rigid:
        from ..model.rigid import require_point_masses

        require_point_masses(chain, "the equivalent (large-payload) system")
    solve = string_response
    if chain.is_rigid:
        from ._rigid import rigid_response as solve
    nf = omegas.size
    w2 = (omegas**2)[:, None]
    if equivalent:
        phi = np.empty((nf, idx.size), dtype=complex)
        u = np.empty_like(phi)
        lo, di, up = chain.linear().system_tridiagonal(equivalent=True)
        for start in range(0, nf, chunk):
            sl = slice(start, start + chunk)
            phi[sl], u[sl] = frf_tridiagonal(lo, di, up, 0.0, 0.0, omegas[sl], chain.lengths, idx)
            if progress:
                progress(min(start + chunk, nf), nf)
        with np.errstate(divide="ignore", invalid="ignore"):
            forms = {
                "angle": lambda: phi, "offset": lambda: u,
                "position": lambda: (1.0 + w2 * u) / -w2,
                "angle_x": lambda: -w2 * phi, "offset_x": lambda: -w2 * u,
                "position_x": lambda: 1.0 + w2 * u,
            }  # fmt: skip
            out: dict[str, Any] = {key: forms[key]() for key in keys}
        out["resonant"] = ~np.isfinite(phi).all(axis=1)
        return out
    X = np.empty((nf, idx.size), dtype=complex)
    u = np.empty_like(X)
    phi = np.empty_like(X)
    res = np.zeros(nf, dtype=bool)
    for start in range(0, nf, chunk):
        sl = slice(start, start + chunk)
        X[sl], u[sl], phi[sl], res[sl] = solve(chain, omegas[sl], idx, d)
        if progress:
            progress(min(start + chunk, nf), nf)
    per_x = {"angle": phi, "offset": u, "position": X}
    dc = omegas == 0
    # the static limit per unit acceleration: every link tilts by A / g; drag has no
    # steady state under a constant acceleration (the cart's speed grows without bound)
    static = np.inf if d.has_drag else 1.0 / chain.g
    dc_value = {
        "angle": static,
        "offset": static * np.cumsum(chain.lengths)[idx] if not d.has_drag else np.inf,
        "position": -np.inf,
    }
    out = {}
    for key in keys:
        name = key.removesuffix("_x")
        if key.endswith("_x"):
            val = per_x[name]
        else:
            with np.errstate(divide="ignore", invalid="ignore"):
                val = per_x[name] / -w2
            if dc.any():
                val[dc] = dc_value[name]
        if res.any():
            val = val.copy() if val is per_x[name] else val  # keep the solve's arrays
            v_ = val[res]
            val[res] = np.where(v_ == 0, 0.0, np.copysign(np.inf, v_.real) + 0j)
        out[key] = val
    out["resonant"] = res
    return out


@dataclass(frozen=True, repr=False)
class FrequencyResponse(Result):
    """A frequency response: complex ``response`` of shape (frequency, mass).

    Attributes
    ----------
    frequencies : ndarray
        The frequencies in ``unit``.
    unit : str
        ``"rad/s"``, ``"hz"`` or ``"Omega"``.
    omega : ndarray
        The same frequencies in rad/s.
    response : ndarray of complex, shape (len(frequencies), len(masses))
        Output per unit input.
    masses : ndarray of int
        Mass numbers (1 = top, n = payload) of the columns.
    output, input : str
        What is measured and what drives (see the module docstring).
    response_unit : str
        Unit of ``response``.
    chain : Chain or None
        The chain (for :meth:`isolation_bands`' Sturm counts).
    resonant : ndarray of bool, shape (len(frequencies),)
        True where a frequency is exactly (to the last bit) a natural frequency of the
        undamped chain; the response there is infinite (``inf`` with the sign of the
        residue, or 0 where the output has a zero there too), never NaN.
    """

    frequencies: NDArray[np.float64]
    unit: str
    omega: NDArray[np.float64]
    response: NDArray[np.complex128]
    masses: NDArray[np.int64]
    output: str
    input: str
    omega0: float
    response_unit: str
    label: str = ""
    gaps: tuple[tuple[float, float], ...] = field(default=())
    resonant: NDArray[np.bool_] = field(default_factory=lambda: np.zeros(0, dtype=bool))
    chain: Any = field(default=None, repr=False, compare=False)

    @property
    def magnitude(self) -> NDArray[np.float64]:
        """``|response|``."""
        return np.abs(self.response)

    @property
    def db(self) -> NDArray[np.float64]:
        """``20 log10 |response|`` (dB re 1 ``response_unit``)."""
        with np.errstate(divide="ignore"):
            return 20 * np.log10(np.abs(self.response))

    @property
    def phase(self) -> NDArray[np.float64]:
        """Phase in degrees."""
        return np.degrees(np.angle(self.response))

    def column(self, mass: int) -> NDArray[np.complex128]:
        """The response of mass number ``mass`` (1-based)."""
        hits = np.flatnonzero(self.masses == mass)
        if hits.size == 0:
            raise ParameterError("mass", f"one of {self.masses.tolist()}", mass)
        return self.response[:, hits[0]]

    def in_unit(self, unit: str) -> NDArray[np.float64]:
        """The frequency axis in another unit."""
        return from_rad_s(self.omega, unit, self.omega0)

    def isolation_bands(
        self, threshold_db: float = -20.0, mass: int | None = None, kind: str = "gap"
    ) -> list[IsolationBand]:
        """Isolation bands of ``mass`` (default: the last column) below ``threshold_db``.

        ``kind="gap"`` (default): only the intervals below the threshold that overlap a
        band gap of the chain and hold none of its natural frequencies (Sturm counts), each
        ``"bragg"`` or ``"truncation-split"``. ``kind="all"``: every interval below the
        threshold (between any two resonances, and the roll-off above the top mode), the
        others of kind ``"dip"``. Edges are interpolated linearly in dB, in ``unit``; each
        band unpacks as ``(low, high)``.

        Examples
        --------
        >>> import numpy as np
        >>> from pendula import Chain
        >>> c = Chain.from_ratios(15, mu=0.25, rho=1e3)
        >>> r = c.frequency_response(np.linspace(1, 3.4, 2000), "Omega", "acceleration")
        >>> [(b.kind, round(b.low, 2), round(b.high, 2)) for b in r.isolation_bands(-120)]
        [('bragg', 1.63, 2.76)]
        >>> len(r.isolation_bands(-120, kind="all"))   # and the roll-off above the top mode
        2
        """
        threshold_db = v.finite_scalar("threshold_db", threshold_db)
        m_ = int(self.masses[-1]) if mass is None else v.positive_int("mass", mass, minimum=0)
        col = 20 * np.log10(np.abs(self.column(m_)))
        return isolation_bands(
            self.chain, self.frequencies, self.unit, self.omega0, col, threshold_db, m_, kind
        )

    @property
    def description(self) -> str:
        """What the response is, in words: ``"angle per cart displacement"``, or for the
        ``"acceleration"`` output (the same for either input) ``"acceleration ratio (mass /
        cart)"``.

        >>> from pendula import Chain
        >>> c = Chain.uniform(2, mass=1.0, length=1.0)
        >>> frequency_response(c, [0.5], output="acceleration").description
        'acceleration ratio (mass / cart)'
        """
        if self.output == "acceleration":
            return "acceleration ratio (mass / cart)"
        return f"{self.output} per cart {self.input}"

    def __repr__(self) -> str:
        return (
            f"FrequencyResponse({self.description}, masses="
            f"{self.masses.tolist()[:6]}{'...' if self.masses.size > 6 else ''}, "
            f"{self.frequencies.size} frequencies {self.frequencies[0]:.4g}.."
            f"{self.frequencies[-1]:.4g} {self.unit})"
        )

    def _repr_html_(self) -> str:
        """The response's levels per mass, with its curve, as a compact HTML table (notebooks)."""
        from ..core.html import frf_html

        return frf_html(self)

    def to_xarray(self) -> Any:
        """An :class:`xarray.Dataset` (frequency first) with the complex response, its
        magnitude in dB and its phase."""
        import xarray as xr

        dims = ("frequency", "mass")
        attrs = {"output": self.output, "input": self.input, "units": self.response_unit}
        return xr.Dataset(
            {
                "response": (dims, self.response, attrs),
                "magnitude_db": (dims, self.db, {"units": f"dB re 1 {self.response_unit}"}),
                "phase": (dims, self.phase, {"units": "degree"}),
                "omega": ("frequency", self.omega, {"units": "rad/s"}),
            },
            coords={
                "frequency": ("frequency", self.frequencies, {"units": self.unit}),
                "mass": ("mass", self.masses, {"long_name": "mass number (1 = top)"}),
            },
            attrs={"omega0": self.omega0, "label": self.label, "frequency_unit": self.unit},
        )

    def plot(self, ax: Any = None, *, unit: str | None = None, **kwargs: Any) -> Any:
        """The magnitude in dB against frequency (gaps shaded when known). Returns the
        figure."""
        from ..plotting.frf import plot_frf

        return plot_frf(self, ax=ax, unit=unit, **kwargs)


def frequency_response(
    chain: Chain,
    frequencies: ArrayLike,
    unit: str = "rad/s",
    output: str = "angle",
    masses: Any = "payload",
    input: str = "displacement",  # noqa: A002 - the natural name
    damping: Damping | dict[str, Any] | None = None,
    equivalent: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> FrequencyResponse:
    """Frequency response of ``chain`` from the cart's motion to ``output`` at ``masses``.

    Parameters
    ----------
    chain : Chain
    frequencies : array_like
        Frequencies (>= 0) in ``unit``.
    unit : {"rad/s", "hz", "Omega"}
    output : {"angle", "offset", "position", "acceleration"}
    masses : "payload", "all", int or sequence of int
        Mass numbers, 1 = top, n = the last mass (which carries the payload).
    input : {"displacement", "acceleration"}
        Per unit cart displacement (m) or acceleration (m/s^2).
    damping : Damping, dict or None
    equivalent : bool
        Use the paper's large-payload equivalent system (``K ~ g m_t diag(l)``, forcing
        ``e_1 / l_1`` kept) instead of the actual chain.
    progress : callable(done, total), optional

    Examples
    --------
    >>> import numpy as np
    >>> from pendula import Chain
    >>> c = Chain.from_ratios(15, mu=0.25, rho=1e3)
    >>> r = c.frequency_response([0.5, 2.2], unit="Omega", output="acceleration")
    >>> bool(r.db[1, 0] < -60)   # inside the band gap the payload hardly moves
    True
    """
    unit = check_unit(unit)
    if output not in OUTPUTS:
        raise ParameterError("output", f"one of {', '.join(OUTPUTS)}", output)
    if input not in INPUTS:
        raise ParameterError("input", f"one of {', '.join(INPUTS)}", input)
    f = v.frequencies("frequencies", frequencies)
    w = to_rad_s(f, unit, chain.omega0)
    if w.max() > MAX_OMEGA:
        raise ParameterError("frequencies", f"at most {MAX_OMEGA:.0e} rad/s", f.max())
    mass_ids = parse_masses(masses, chain.n)
    order = np.argsort(mass_ids, kind="stable")
    idx = mass_ids[order] - 1
    check_memory(16.0 * 8 * f.size * idx.size, f"a response of {f.size} x {idx.size}")
    key = "position" if output in ("position", "acceleration") else output
    if output == "acceleration" or input == "displacement":
        key += "_x"
    out = _responses(chain, w, idx, as_damping(damping), equivalent, progress, (key,))
    inv = np.empty_like(order)
    inv[order] = np.arange(order.size)
    resp = out[key][:, inv]
    return FrequencyResponse(
        gaps=_known_gaps(chain),
        frequencies=f,
        unit=unit,
        omega=w,
        response=np.asarray(resp, dtype=complex),
        masses=mass_ids,
        output=output,
        input=input,
        omega0=chain.omega0,
        response_unit=_UNITS[(output, input)],
        label=("equivalent " if equivalent else "") + (chain.name or "chain"),
        resonant=out["resonant"],
        chain=chain,
    )


def _known_gaps(chain: Chain) -> tuple[tuple[float, float], ...]:
    """The large-payload lattice's gaps (rad/s) when the chain is periodic with a payload,
    for shading plots; empty otherwise."""
    from ..lattice.bands import MAX_CELL, band_gaps
    from ..lattice.equivalent import detect_period

    if chain.payload <= 0:
        return ()
    if chain.is_rigid:
        from ..lattice.rigid import rigid_period

        if rigid_period(chain) > MAX_CELL:
            return ()
    elif detect_period(chain.masses, chain.lengths) > MAX_CELL:
        return ()
    return tuple(band_gaps(chain))
