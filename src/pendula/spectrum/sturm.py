"""Sturm counts: how many natural frequencies lie below a frequency, in O(n), no eigensolve."""

from __future__ import annotations

from typing import TYPE_CHECKING, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.units import to_rad_s
from .eigvals import sturm_counts

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["sturm_count", "count_in_band", "omega2_counts"]


@overload
def sturm_count(chain: Chain, frequency: float, unit: str = "rad/s") -> int: ...
@overload
def sturm_count(
    chain: Chain, frequency: ArrayLike, unit: str = "rad/s"
) -> int | NDArray[np.int64]: ...


def sturm_count(chain: Chain, frequency: ArrayLike, unit: str = "rad/s") -> int | NDArray[np.int64]:
    """Number of natural frequencies of ``chain`` strictly below ``frequency``.

    Uses the stationary qd (Sturm sequence) recursion on the factored beaded-string form,
    the one :func:`~pendula.compute_modes` bisects: O(n) per frequency, no eigenvalues
    computed, exact at any spread of frequencies (mixed relative stability: the count is
    that of a chain whose data differ from the given ones by a few rounding errors).

    Returns
    -------
    int or ndarray of int
        A Python ``int`` for a scalar ``frequency``; an array of the same shape for an
        array.

    Examples
    --------
    >>> from pendula import Chain
    >>> c = Chain.from_ratios(15, mu=0.25, rho=1e3)
    >>> c.sturm_count(2.0, unit="Omega")   # modes below the gap (sqrt(2)..2 sqrt(2))
    8
    >>> c.sturm_count([1.0, 2.0, 3.0], unit="Omega").tolist()
    [5, 8, 11]
    """
    scalar = np.ndim(frequency) == 0
    f = v.frequencies("frequency", frequency)
    w = np.asarray(to_rad_s(f, unit, chain.omega0), dtype=float)
    counts = omega2_counts(chain, (w**2).ravel())
    if scalar:
        return int(counts[0])
    return np.asarray(counts).reshape(np.shape(w))


def omega2_counts(chain: Chain, w2: ArrayLike) -> NDArray[np.int64]:
    """Number of natural frequencies with ``omega^2`` below each of ``w2`` (rad^2/s^2): the
    factored string for point masses, the tridiagonal pencil for rigid-body links."""
    w2 = np.ascontiguousarray(np.asarray(w2, dtype=float).ravel())
    if chain.is_rigid:
        from ._rigid import rigid_counts

        return rigid_counts(chain, w2)
    D, dl2 = chain.linear().ldl_factors
    return np.asarray(sturm_counts(D, dl2, w2, ldl=True))


def count_in_band(chain: Chain, low: float, high: float, unit: str = "rad/s") -> int:
    """Number of natural frequencies in ``[low, high)``."""
    lo_hi = np.asarray(sturm_count(chain, [low, high], unit=unit))
    return int(lo_hi[1] - lo_hi[0])
