"""Natural frequencies and mode shapes from the factored beaded-string form: eigenvalues
by :func:`~pendula.spectrum.eigvals.ldl_eigenvalues`, shapes at those same eigenvalues by
:func:`~pendula.spectrum.shapes.string_shapes`."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ..core import validate as v
from ..core.errors import ParameterError, TooLargeError
from ..core.results import Result
from ..core.units import check_memory, to_rad_s
from ..model.linear import offsets_to_angles
from .eigvals import ldl_eigenvalues, sturm_counts
from .shapes import string_shapes

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["Modes", "compute_modes", "WORK_LIMIT"]

#: Largest number of (modes x links) one call computes: all modes of a 200,000-link chain,
#: about two minutes; beyond it :func:`compute_modes` refuses (ask for ``k`` or ``band``).
WORK_LIMIT = 4e10
#: Measured cost per mode and link (two threads), for the estimate in the refusal.
SECONDS_PER_MODE_LINK = 3e-9


@dataclass(frozen=True, repr=False)
class Modes(Result):
    """Natural frequencies (ascending) and, on request, mode shapes of a chain.

    Attributes
    ----------
    omega : ndarray, shape (k,)
        Natural frequencies, rad/s.
    omega0 : float
        Reference frequency of the chain, rad/s (for the ``Omega`` view).
    offsets : ndarray, shape (k, n) or None
        Mode shapes as horizontal offsets ``u`` from the cart, mass-normalised
        (``u^T m u = 1``; with rigid-body links ``u^T M_u u = 1``, the tridiagonal mass
        matrix of :mod:`pendula.model.rigid`), mode first.
    angles : ndarray, shape (k, n) or None
        The same shapes as link angles ``phi``.
    index : ndarray of int
        Position of each mode in the whole spectrum (0 = lowest).
    """

    omega: NDArray[np.float64]
    omega0: float
    index: NDArray[np.int64]
    offsets: NDArray[np.float64] | None = None
    angles: NDArray[np.float64] | None = None
    chain: Chain | None = field(default=None, compare=False)

    @property
    def hz(self) -> NDArray[np.float64]:
        """Natural frequencies in Hz."""
        return self.omega / (2 * np.pi)

    @property
    def Omega(self) -> NDArray[np.float64]:  # noqa: N802 - the paper's symbol
        """Natural frequencies over ``omega0`` (the paper's Omega)."""
        return self.omega / self.omega0

    @property
    def poles(self) -> NDArray[np.complex128]:
        """Undamped poles ``+- i omega`` in the s plane, rad/s (upper half first)."""
        return np.concatenate((1j * self.omega, -1j * self.omega))

    def __len__(self) -> int:
        return int(self.omega.size)

    def __repr__(self) -> str:
        shown = ", ".join(f"{x:.4g}" for x in self.Omega[:6])
        more = ", ..." if self.omega.size > 6 else ""
        return f"Modes(k={self.omega.size}, Omega=[{shown}{more}], omega0={self.omega0:.4g} rad/s)"

    def _repr_html_(self) -> str:
        """The natural frequencies, with a pole chart, as a compact HTML table (notebooks)."""
        from ..core.html import modes_html

        return modes_html(self)

    def to_xarray(self) -> Any:
        """An :class:`xarray.Dataset` with the frequencies (and shapes) on a ``mode`` axis."""
        import xarray as xr

        coords: dict[str, Any] = {"mode": self.index}
        data: dict[str, Any] = {
            "omega": ("mode", self.omega, {"units": "rad/s", "long_name": "natural frequency"}),
            "hz": ("mode", self.hz, {"units": "Hz"}),
            "Omega": ("mode", self.Omega, {"units": "1", "long_name": "omega / omega0"}),
        }
        if self.offsets is not None and self.angles is not None:
            coords["mass"] = np.arange(1, self.offsets.shape[1] + 1)
            data["offset_shape"] = (("mode", "mass"), self.offsets, {"units": "kg^-1/2"})
            data["angle_shape"] = (("mode", "mass"), self.angles, {"units": "rad kg^-1/2 / m"})
        return xr.Dataset(data, coords=coords, attrs={"omega0": self.omega0})

    def plot(
        self,
        ax: Any = None,
        *,
        unit: str = "Omega",
        shapes: int = 0,
        kind: str = "poles",
        gaps: Any = None,
    ) -> Any:
        """Pole chart (``kind="poles"``, the paper's pole-distribution panels) and,
        optionally, the first ``shapes`` mode shapes; or (``kind="stem"``) the natural
        frequencies as stems against the mode number with ``gaps`` (rad/s pairs) shaded.
        Returns the matplotlib figure."""
        from ..core.errors import ParameterError
        from ..core.units import check_unit

        unit = check_unit(unit)
        shapes = v.positive_int("shapes", shapes, minimum=0)
        from ..plotting.modes import plot_mode_stems, plot_modes

        if kind == "stem":
            return plot_mode_stems(self, ax=ax, unit=unit, gaps=gaps)
        if kind != "poles":
            raise ParameterError("kind", "'poles' or 'stem'", kind)
        return plot_modes(self, ax=ax, unit=unit, shapes=shapes)


def compute_modes(
    chain: Chain,
    k: int | None = None,
    band: tuple[float, float] | None = None,
    unit: str = "rad/s",
    shapes: bool = False,
) -> Modes:
    """Natural frequencies (and mode shapes) of ``chain``.

    Parameters
    ----------
    chain : Chain
    k : int, optional
        Only the ``k`` lowest modes.
    band : (low, high), optional
        Only the modes with frequencies in ``[low, high]`` (in ``unit``).
    unit : {"rad/s", "hz", "Omega"}
        Unit of ``band``.
    shapes : bool
        Also compute the mode shapes (``O(n)`` memory per mode).

    Returns
    -------
    Modes
        Every frequency to full relative accuracy (the factored form of the beaded string,
        whatever the spread of masses, lengths and payload); ``modes()``, ``modes(k)``,
        ``modes(band=...)``, the shapes and :func:`~pendula.sturm_count` use the same
        eigenvalues and the same Sturm counts.

    Raises
    ------
    TooLargeError
        If the number of modes asked for times the number of links exceeds
        :data:`WORK_LIMIT` (``4e10``: all modes of a 200,000-link chain, about two minutes;
        all modes of 10^7 links would take days). The message gives the estimated time;
        ask for ``k`` or ``band`` instead (the 20 lowest of 10^6 links take under a second).

    Examples
    --------
    >>> from pendula import Chain
    >>> m = Chain.from_ratios(15, mu=0.25, rho=1e3).modes()
    >>> [round(float(x), 3) for x in m.Omega[7:9]]   # the poles around the band gap
    [1.409, 2.838]
    """
    if k is not None and band is not None:
        raise ParameterError("k and band", "not both given")
    n = chain.n
    select: dict[str, Any] = {}
    if k is not None:
        k = min(v.positive_int("k", k), n)
        if k < n:
            select["index_range"] = (0, k)
    elif band is not None:
        lo, hi = v.pair("band", band, "(low, high) with 0 <= low <= high, finite")
        if not (np.isfinite(lo) and np.isfinite(hi) and 0 <= lo <= hi):
            raise ParameterError("band", "(low, high) with 0 <= low <= high, finite", band)
        wl, wh = to_rad_s([lo, hi], unit, chain.omega0)
        # the band is closed: [low, high] in omega, [low^2, high^2] in omega^2
        select["value_range"] = (float(wl) ** 2, float(np.nextafter(float(wh) ** 2, np.inf)))
    if band is None:
        _check_work(k if k is not None else n, n)  # before any O(n) work
    if chain.is_rigid:
        return _rigid_modes(chain, select, shapes)
    lin = chain.linear()
    D, dl2 = lin.ldl_factors
    if band is not None:
        lo2, hi2 = select["value_range"]
        first, last = (int(c) for c in sturm_counts(D, dl2, [lo2, hi2], ldl=True))
        nmodes = last - first
        _check_work(nmodes, n)
    else:
        first, nmodes = 0, (k if k is not None else n)
    if shapes:
        check_memory(8.0 * 2 * nmodes * n, f"{nmodes} mode shapes of {n} masses")
    # Sturm-safeguarded Laguerre iteration on the string's factored form, vectorised across
    # the eigenvalues (O(n) per eigenvalue and iteration), to full relative accuracy; the
    # shapes are computed at these same eigenvalues
    w2 = np.asarray(ldl_eigenvalues(D, dl2, **select), dtype=float)
    index = np.arange(first, first + w2.size)
    omega = np.sqrt(w2)
    offsets = angles = None
    if shapes:
        y = string_shapes(
            lin.bead_masses, lin.springs, w2, index, lambda: lin.symmetric_tridiagonal
        )
        u = y / np.sqrt(chain.point_masses)
        # sign convention: the payload's offset is >= 0
        sign = np.where(u[:, -1] < 0, -1.0, 1.0)
        u *= sign[:, None]
        offsets = u
        angles = offsets_to_angles(u, chain.lengths)
    return Modes(
        omega=omega, omega0=chain.omega0, index=index, offsets=offsets, angles=angles, chain=chain
    )


def _rigid_modes(chain: Chain, select: dict[str, Any], shapes: bool) -> Modes:
    """The same for a chain with rigid-body links: Sturm bisection of the tridiagonal
    pencil (:mod:`pendula.spectrum._rigid`)."""
    from ._rigid import rigid_counts, rigid_eigenvalues, rigid_shapes

    n = chain.n
    if "value_range" in select:
        lo2, hi2 = select["value_range"]
        first, last = (int(c) for c in rigid_counts(chain, [lo2, hi2]))
        _check_work(last - first, n)
    w2, first = rigid_eigenvalues(chain, **select)
    if shapes:
        check_memory(8.0 * 2 * w2.size * n, f"{w2.size} mode shapes of {n} masses")
    offsets = angles = None
    if shapes:
        u = rigid_shapes(chain, w2)
        u *= np.where(u[:, -1] < 0, -1.0, 1.0)[:, None]
        offsets = u
        angles = offsets_to_angles(u, chain.lengths)
    index = np.arange(first, first + w2.size)
    return Modes(
        omega=np.sqrt(w2), omega0=chain.omega0, index=index, offsets=offsets, angles=angles,
        chain=chain,
    )  # fmt: skip


def _check_work(nmodes: int, n: int) -> None:
    """Refuse eigenvalue work beyond :data:`WORK_LIMIT` (modes x links), with the estimate."""
    work = float(nmodes) * float(n)
    if work > WORK_LIMIT:
        hours = work * SECONDS_PER_MODE_LINK / 3600
        raise TooLargeError(
            f"{nmodes} modes of a {n}-link chain would take about {hours:.3g} h "
            f"(modes x links = {work:.3g} > {WORK_LIMIT:.3g}); ask for the lowest few with "
            "k=..., or for those in a frequency band with band=(low, high)"
        )
