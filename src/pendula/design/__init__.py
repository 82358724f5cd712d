"""Design: the chain that isolates a band under constraints (specification, exact gradients,
the stages of the search in :mod:`pendula.design.stages`); the robustness of a given chain to
its parts' tolerances and the physics of disorder are the subpackage
:mod:`pendula.design.analysis`.

>>> from pendula.design import DesignSpec, design   # also pendula.design_chain, pendula.DesignSpec
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

__all__ = [
    "Design", "DesignInfeasible", "DesignSpec", "ParetoFront", "Robustness", "design",
    "level_gradient", "pareto_front",
]  # fmt: skip

# The optimiser loads on first use (scipy.optimize), so that the tolerance and disorder
# modules of this layer import without it.
_LAZY = {
    "design": ("optimize", "design"),
    "DesignInfeasible": ("optimize", "DesignInfeasible"),
    "DesignSpec": ("spec", "DesignSpec"),
    "Design": ("result", "Design"),
    "level_gradient": ("gradients", "level_gradient"),
    "Robustness": ("robustness", "Robustness"),
    "ParetoFront": ("pareto", "ParetoFront"),
    "pareto_front": ("pareto", "pareto_front"),
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        mod, attr = _LAZY[name]
        return getattr(import_module(f".{mod}", __name__), attr)
    raise AttributeError(f"module 'pendula.design' has no attribute {name!r}")
