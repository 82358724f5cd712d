"""What the explorer shows, computed from its settings through pendula's public API.

:func:`compute_views` turns :class:`~pendula.explore.state.Settings` into :class:`Views`:
the band diagram and gaps of the equivalent lattice (:func:`pendula.dispersion`,
:meth:`Chain.band_gaps`), the attenuation per cell in each gap (the complex band
structure), the payload's frequency response with its isolation bands and the natural
frequencies in view (:meth:`Chain.frequency_response`, :meth:`Chain.modes`), and the pole
chart (:func:`pendula.pole_zero_map`). Everything is O(n) per frequency; the few analyses
that are not (all the modes, dense damped poles, isolation bands' finite-chain gaps) are
done only up to the sizes in :data:`LIMITS` and otherwise replaced by a note.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..core.errors import ParameterError
from ..core.units import from_rad_s, to_rad_s
from ..frequency.frf import FrequencyResponse
from ..frequency.isolation import IsolationBand
from ..frequency.poles import PoleZeroMap, pole_zero_map
from ..lattice.bands import BandGaps, Dispersion, complex_bands, dispersion
from ..model.chain import Chain
from ..model.damping import Damping
from .state import Settings

__all__ = ["Views", "compute_views", "cached_views", "LIMITS", "gap_edges_text", "FRF_POINTS"]

#: Number of frequencies of the payload's response.
FRF_POINTS = 801
#: Largest chains for the analyses that cost more than O(n) per frequency.
LIMITS = {
    "modes": 5000,  # every natural frequency in view (O(n) each)
    "poles": 2000,  # undamped poles (all modes)
    "damped_poles": 150,  # dense eigenvalues of the damped state space
    "isolation": 5000,  # the finite chain's gaps for the isolation bands
}


@dataclass(frozen=True)
class Views:
    """Everything the page draws for one setting of its controls.

    Frequencies are in ``unit`` (``"Omega"`` or ``"hz"``); ``omega0`` converts.

    Attributes
    ----------
    chain, damping : Chain, Damping
    unit : str
    view : (float, float)
        The frequency range of the views.
    band : (float, float)
        The band of interest.
    dispersion : Dispersion or None
        The equivalent lattice's Bloch bands (None for a chain without a repeating cell).
    gaps : list of (float, float)
        The lattice's band gaps in ``unit``.
    attenuation : list of float
        The largest attenuation per cell (nepers) inside each gap.
    frf : FrequencyResponse
        The payload's acceleration per cart acceleration.
    isolation : list of IsolationBand or None
    natural : ndarray or None
        The natural frequencies in view (None beyond :data:`LIMITS`).
    mode_count : int
        How many natural frequencies lie in view (Sturm count).
    poles : PoleZeroMap or None
    band_worst_db : float
        The payload's worst level over the band of interest.
    band_modes : int
        Natural frequencies inside the band of interest.
    notes : list of str
        What was left out and why.
    seconds : float
        Compute time.
    """

    chain: Chain
    damping: Damping
    unit: str
    view: tuple[float, float]
    band: tuple[float, float]
    dispersion: Dispersion | None
    gaps: list[tuple[float, float]]
    attenuation: list[float]
    frf: FrequencyResponse
    isolation: list[IsolationBand] | None
    natural: NDArray[np.float64] | None
    mode_count: int
    poles: PoleZeroMap | None
    band_worst_db: float
    band_modes: int
    notes: list[str] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def omega0(self) -> float:
        return self.chain.omega0

    def to_unit(self, omega: Any) -> NDArray[np.float64]:
        """rad/s to the views' unit."""
        return np.asarray(from_rad_s(np.asarray(omega, dtype=float), self.unit, self.omega0))


def _attenuation(chain: Chain, gaps: BandGaps) -> list[float]:
    out = []
    for lo, hi in gaps:
        lo = max(lo, 1e-9 * hi)
        w = np.linspace(lo, hi, 66)[1:-1]
        out.append(float(np.max(complex_bands(chain, w).alpha)))
    return out


def _view_range(
    top: float | None, band: tuple[float, float], unit: str, omega0: float
) -> tuple[float, float]:
    hi = 1.1 * band[1]
    if top is not None:
        hi = max(hi, 1.25 * float(from_rad_s(top, unit, omega0)))
    return hi / FRF_POINTS, hi


def compute_views(settings: Settings) -> Views:
    """Compute every view of the page for ``settings``.

    Raises :class:`~pendula.ParameterError` (or another :class:`~pendula.PendulaError`)
    with the library's message for a bad control value.

    Examples
    --------
    >>> v = compute_views(Settings(n=15, mu=0.25, log10_rho=3.0))
    >>> [(round(lo, 4), round(hi, 4)) for lo, hi in v.gaps]
    [(1.4142, 2.8284)]
    >>> [b.kind for b in v.isolation]
    ['bragg']
    """
    t0 = time.perf_counter()
    chain = settings.chain()
    damping = settings.damping()
    band = settings.band_interval()
    threshold = settings.threshold()
    unit = settings.unit
    notes: list[str] = []
    disp: Dispersion | None
    try:
        disp = dispersion(chain, nbeta=101)
        gaps_rad = disp.gaps
        top: float | None = float(disp.edges.max())
    except ParameterError as exc:  # no repeating cell short enough for a Bloch analysis
        disp, gaps_rad, top = None, BandGaps((), chain.omega0), None
        notes.append(f"no band diagram: {exc}")
    gaps = (
        [(float(a), float(b)) for a, b in from_rad_s(np.array(gaps_rad.rad_s), unit, chain.omega0)]
        if len(gaps_rad)
        else []
    )
    attenuation = _attenuation(chain, gaps_rad) if disp is not None else []
    view = _view_range(top, band, unit, chain.omega0)
    f = np.linspace(view[0], view[1], FRF_POINTS)
    with np.errstate(divide="ignore"):
        frf = chain.frequency_response(f, unit=unit, output="acceleration", damping=damping)
    n = chain.n
    isolation = None
    if n <= LIMITS["isolation"]:
        with np.errstate(divide="ignore"):
            isolation = frf.isolation_bands(threshold_db=threshold)
    else:
        notes.append(f"isolation bands: computed for n <= {LIMITS['isolation']}")
    w_view = to_rad_s(np.array(view), unit, chain.omega0)
    mode_count = int(chain.sturm_count(w_view[1]) - chain.sturm_count(w_view[0]))
    poles = None
    limit = LIMITS["poles"] if damping.is_zero else LIMITS["damped_poles"]
    if n <= limit:
        poles = pole_zero_map(chain, damping=damping, zeros=False)
    else:
        kind = "undamped" if damping.is_zero else "damped"
        notes.append(f"pole chart: {kind} poles drawn for n <= {limit}")
    natural = None
    if poles is not None and damping.is_zero:  # the undamped poles are +-i omega_k
        w = np.sort(poles.poles.imag[poles.poles.imag > 0])
        natural = from_rad_s(w[(w >= w_view[0]) & (w <= w_view[1])], unit, chain.omega0)
    elif n <= LIMITS["modes"]:
        m = chain.modes(band=view, unit=unit)
        natural = np.asarray(m.Omega if unit == "Omega" else m.hz, dtype=float)
    else:
        notes.append(f"{mode_count} natural frequencies in view; drawn for n <= {LIMITS['modes']}")
    w_band = to_rad_s(np.array(band), unit, chain.omega0)
    band_modes = int(chain.sturm_count(w_band[1]) - chain.sturm_count(w_band[0]))
    inside = (f >= band[0]) & (f <= band[1])
    db = frf.db[:, 0]
    worst = float(np.max(db[inside])) if inside.any() else float("nan")
    return Views(
        chain=chain,
        damping=damping,
        unit=unit,
        view=view,
        band=band,
        dispersion=disp,
        gaps=gaps,
        attenuation=attenuation,
        frf=frf,
        isolation=isolation,
        natural=natural,
        mode_count=mode_count,
        poles=poles,
        band_worst_db=worst,
        band_modes=band_modes,
        notes=notes,
        seconds=time.perf_counter() - t0,
    )


def gap_edges_text(views: Views, digits: int = 4) -> str:
    """The gap edges as the page shows them: ``"1.4142 - 2.8284"`` per gap, ``"; "``
    between gaps, ``"none"`` without gaps, in the views' unit.

    >>> gap_edges_text(compute_views(Settings(n=15, mu=0.25)))
    '1.4142 - 2.8284'
    """
    if not views.gaps:
        return "none"
    return "; ".join(f"{lo:.{digits}f} - {hi:.{digits}f}" for lo, hi in views.gaps)


#: Views kept for reuse, by settings: every new page starts from the default settings, so
#: its first view is computed once per server, not once per session.
CACHE_SIZE = 8
_cache: OrderedDict[Settings, Views] = OrderedDict()
_cache_lock = threading.Lock()


def cached_views(settings: Settings) -> tuple[Views, bool]:
    """:func:`compute_views` through a small cache shared by the sessions of one server:
    ``(views, True)`` when ``settings`` were computed before. Views are never changed
    after they are computed, so sessions may share them. A chain from a file is keyed by
    the chain object itself (its session's)."""
    with _cache_lock:
        hit = _cache.get(settings)
        if hit is not None:
            _cache.move_to_end(settings)
            return hit, True
    views = compute_views(settings)
    with _cache_lock:
        _cache[settings] = views
        while len(_cache) > CACHE_SIZE:
            _cache.popitem(last=False)
    return views, False
