"""pendula: dynamics, band gaps and isolation design of chains of pendulums.

A cart carries a chain of massless links and point masses ending in a payload. pendula
builds the exact linear model (tridiagonal structure, O(n) analyses), natural frequencies,
frequency responses, the paper's equivalent lattice and its band gaps, and linear and
nonlinear simulations.

>>> import pendula
>>> chain = pendula.Chain.from_ratios(15, mu=0.25, rho=1e3)
>>> [round(float(x), 3) for x in chain.modes().Omega[7:9]]
[1.409, 2.838]
"""

from __future__ import annotations

from importlib import import_module
from importlib.metadata import PackageNotFoundError, version
from typing import Any

from .chain import Chain
from .errors import ChainFileError, ParameterError, PendulaError, TooLargeError
from .linear import LinearModel
from .modes import Modes

try:
    __version__ = version("pendula")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0"

__all__ = [
    "Chain",
    "LinearModel",
    "Modes",
    "PendulaError",
    "ParameterError",
    "ChainFileError",
    "TooLargeError",
    "Damping",
    "FrequencyResponse",
    "EquivalentLattice",
    "Dispersion",
    "dispersion",
    "excitations",
    "__version__",
]

# Heavier parts load on first use so that ``import pendula`` stays light.
_LAZY = {
    "Damping": ("damping", "Damping"),
    "FrequencyResponse": ("frf", "FrequencyResponse"),
    "EquivalentLattice": ("lattice", "EquivalentLattice"),
    "Dispersion": ("bands", "Dispersion"),
    "dispersion": ("bands", "dispersion"),
    "excitations": ("excitations", None),
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        mod_name, attr = _LAZY[name]
        mod = import_module(f".{mod_name}", __name__)
        return mod if attr is None else getattr(mod, attr)
    raise AttributeError(f"module 'pendula' has no attribute {name!r}")
