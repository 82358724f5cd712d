"""Sturm counts: how many natural frequencies lie below a frequency, in O(n), no eigensolve."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import validate as v
from ..core.units import to_rad_s
from .eigvals import sturm_counts

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["sturm_count", "count_in_band"]


def sturm_count(chain: Chain, frequency: ArrayLike, unit: str = "rad/s") -> NDArray[np.int64]:
    """Number of natural frequencies of ``chain`` strictly below ``frequency``.

    Uses the LDL^T (Sturm sequence) recursion on the symmetric tridiagonal beaded-string
    form: O(n) per frequency, no eigenvalues computed.

    Examples
    --------
    >>> from pendula import Chain
    >>> c = Chain.from_ratios(15, mu=0.25, rho=1e3)
    >>> int(c.sturm_count(2.0, unit="Omega")[0])   # modes below the gap (sqrt(2)..2 sqrt(2))
    8
    """
    f = v.frequencies("frequency", frequency)
    w = to_rad_s(f, unit, chain.omega0)
    D, dl2 = chain.linear().ldl_factors
    return sturm_counts(D, dl2, w**2, ldl=True)


def count_in_band(chain: Chain, low: float, high: float, unit: str = "rad/s") -> int:
    """Number of natural frequencies in ``[low, high)``."""
    lo_hi = sturm_count(chain, [low, high], unit=unit)
    return int(lo_hi[1] - lo_hi[0])
