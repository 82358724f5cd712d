"""The explorer's nonlinear steady states: the payload's level over the band of interest at
one cart amplitude, by harmonic balance (:func:`pendula.nonlinear_frequency_response`).

:func:`steady_states` turns :class:`~pendula.explore.state.Settings` and a cart amplitude
into :class:`SteadyStates`, the overlay the page draws on its frequency response. It is
kept responsive by a cap on the chain (:data:`MAX_LINKS`), a coarse grid
(:data:`POINTS` frequencies: the continuation's steps are no longer than its spacing)
and few harmonics (:data:`HARMONICS`); the Floquet stability is not computed (it costs
about a minute at 15 links). :func:`cached_steady_states` keeps results by settings like
:func:`~pendula.explore.compute.cached_views`.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..core.errors import ParameterError
from ..nonlinear import nonlinear_frequency_response
from .state import Settings

__all__ = [
    "SteadyStates",
    "steady_states",
    "cached_steady_states",
    "check_steady",
    "MAX_LINKS",
    "POINTS",
    "HARMONICS",
]

#: Longest chain the page balances. One press at a cart amplitude of 1 mm over the default
#: band of interest took 1.8 s at 60 links and 3.1 s at 80 (measured 2026-12-23 on the
#: shared 2-core machine), growing with the amplitude (more continuation steps).
MAX_LINKS = 60
#: Frequencies of the grid over the band of interest (the continuation's largest step).
POINTS = 31
#: Harmonics of the balance.
HARMONICS = 3


@dataclass(frozen=True)
class SteadyStates:
    """The payload's nonlinear steady states over the band of interest at one amplitude.

    Attributes
    ----------
    amplitude : float
        The cart's amplitude ``A`` (m), ``x = A cos(omega t)``.
    unit : str
        Frequency unit (the page's).
    frequencies, db : ndarray
        The continuation's points and the payload's total level (RMS over the harmonics,
        acceleration per the cart's, dB), in the order traced (a fold turns back).
    folds : ndarray
        The folds' frequencies.
    stability_known : bool
    stable : ndarray of bool
        Per point (all False when the stability is not known).
    worst_db, worst_frequency : float
        The largest level over the band of interest, on every solution there, and where.
    harmonics : int
    seconds : float
    """

    amplitude: float
    unit: str
    frequencies: NDArray[np.float64]
    db: NDArray[np.float64]
    folds: NDArray[np.float64]
    stability_known: bool
    stable: NDArray[np.bool_]
    worst_db: float
    worst_frequency: float
    harmonics: int
    seconds: float = 0.0


def check_steady(settings: Settings) -> None:
    """Refuse, in one line naming the control, what the page does not balance: a chain of
    more than :data:`MAX_LINKS` links, or a modal damping ratio (the nonlinear model has
    joint dampers and drag only).

    >>> check_steady(Settings(n=80))  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    pendula.core.errors.ParameterError: n must be at most 60 links for the explorer's ...
    """
    n = settings.chain().n
    if n > MAX_LINKS:
        raise ParameterError(
            "n",
            f"at most {MAX_LINKS} links for the explorer's steady states "
            "(longer chains: pendula nonlinear)",
            n,
        )
    if settings.damping().zeta:
        raise ParameterError(
            "modal damping ratio",
            "0 for the steady states (the nonlinear model has joint dampers and drag only)",
            settings.zeta,
        )


def steady_states(
    settings: Settings, amplitude: float | None, harmonics: int = HARMONICS, points: int = POINTS
) -> SteadyStates:
    """The payload's nonlinear level over the band of interest of ``settings`` at the cart
    amplitude ``amplitude`` (m): :func:`pendula.nonlinear_frequency_response` on
    ``points`` frequencies spanning the band, the page's joint dampers and drag.

    >>> s = steady_states(Settings(n=6, band=(1.5, 2.5)), 1e-3, points=5)
    >>> round(float(s.frequencies[0]), 9), round(float(s.frequencies[-1]), 9)
    (1.5, 2.5)
    """
    t0 = time.perf_counter()
    if amplitude is None:
        raise ParameterError("cart amplitude", "a number of metres > 0 (the box is empty)")
    check_steady(settings)
    chain, damping = settings.chain(), settings.damping()
    lo, hi = settings.band_interval()
    r = nonlinear_frequency_response(
        chain,
        np.linspace(lo, hi, points),
        [amplitude],
        harmonics=harmonics,
        unit=settings.unit,
        output="acceleration",
        damping=damping,
        stability=False,
    )
    b = r.branches[0]
    worst, where = r.worst(lo, hi)
    return SteadyStates(
        amplitude=float(amplitude),
        unit=settings.unit,
        frequencies=np.asarray(b.frequencies, dtype=float),
        db=np.asarray(b.total_db, dtype=float),
        folds=np.asarray(b.fold_frequencies, dtype=float),
        stability_known=bool(b.stability_known),
        stable=np.asarray(b.stable, dtype=bool),
        worst_db=float(20 * np.log10(worst[0])),
        worst_frequency=float(where[0]),
        harmonics=r.harmonics,
        seconds=time.perf_counter() - t0,
    )


CACHE_SIZE = 8
_cache: OrderedDict[tuple[Settings, float | None], SteadyStates] = OrderedDict()
_lock = threading.Lock()


def cached_steady_states(settings: Settings, amplitude: float | None) -> tuple[SteadyStates, bool]:
    """:func:`steady_states` through a small cache shared by the server's sessions:
    ``(result, True)`` when these settings and amplitude were balanced before."""
    key = (settings, amplitude)
    with _lock:
        hit = _cache.get(key)
        if hit is not None:
            _cache.move_to_end(key)
            return hit, True
    out = steady_states(settings, amplitude)
    with _lock:
        _cache[key] = out
        while len(_cache) > CACHE_SIZE:
            _cache.popitem(last=False)
    return out, False
