"""Frequency units and the memory budget.

pendula works in SI units internally (rad/s, kg, m, s). Frequencies can be given and
reported in three units:

``"rad/s"``
    angular frequency omega.
``"hz"``
    cyclic frequency omega / (2 pi).
``"Omega"``
    the paper's non-dimensional frequency omega / omega0, with
    omega0 = sqrt(rho g / l) (see :attr:`pendula.Chain.omega0`).

Examples
--------
>>> from pendula.core.units import to_rad_s, from_rad_s
>>> round(float(to_rad_s(1.0, "hz", omega0=1.0)), 6)
6.283185
>>> float(from_rad_s(2.0, "Omega", omega0=4.0))
0.5
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import ParameterError, TooLargeError

__all__ = [
    "FrequencyUnit",
    "UNITS",
    "check_unit",
    "unit_name",
    "to_rad_s",
    "from_rad_s",
    "MEMORY_LIMIT_BYTES",
    "check_memory",
]

FrequencyUnit = Literal["rad/s", "hz", "Omega"]
UNITS: tuple[str, ...] = ("rad/s", "hz", "Omega")
_ALIASES = {"rad/s": "rad/s", "rads": "rad/s", "rad": "rad/s", "hz": "hz", "omega": "Omega"}

#: Largest array (in bytes) pendula allocates on a user's behalf before refusing.
MEMORY_LIMIT_BYTES: int = 4 * 1024**3


def check_unit(unit: str) -> str:
    """Return the canonical spelling of a frequency unit or raise ``ParameterError``."""
    key = str(unit).strip()
    canon = _ALIASES.get(key.lower())
    if canon is None:
        raise ParameterError("unit", "one of 'rad/s', 'hz', 'Omega'", unit)
    return canon


def unit_name(unit: str) -> str:
    """A frequency unit as printed beside a number: ``"Hz"``, ``"rad/s"`` or ``"Omega"``.

    >>> unit_name("hz"), unit_name("Omega")
    ('Hz', 'Omega')
    """
    canon = check_unit(unit)
    return "Hz" if canon == "hz" else canon


def to_rad_s(values: ArrayLike, unit: str, omega0: float) -> NDArray[np.float64]:
    """Convert frequencies from ``unit`` to rad/s."""
    unit = check_unit(unit)
    v = np.asarray(values, dtype=float)
    if unit == "hz":
        return 2 * np.pi * v
    if unit == "Omega":
        return omega0 * v
    return v


def from_rad_s(values: ArrayLike, unit: str, omega0: float) -> NDArray[np.float64]:
    """Convert frequencies from rad/s to ``unit``."""
    unit = check_unit(unit)
    v = np.asarray(values, dtype=float)
    if unit == "hz":
        return v / (2 * np.pi)
    if unit == "Omega":
        return v / omega0
    return v


def check_memory(nbytes: float, what: str) -> None:
    """Refuse an allocation above :data:`MEMORY_LIMIT_BYTES` with a clear message."""
    if nbytes > MEMORY_LIMIT_BYTES:
        raise TooLargeError(
            f"{what} would need {nbytes / 1024**3:.3g} GiB, above the limit of "
            f"{MEMORY_LIMIT_BYTES / 1024**3:.3g} GiB (pendula.core.units.MEMORY_LIMIT_BYTES); "
            "use the structured (tridiagonal) form instead"
        )
