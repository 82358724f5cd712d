"""Design: the chain that isolates a band under constraints (specification, exact gradients,
optimisation), its robustness to part tolerances, and the physics of disorder.

The layer's name is also the public function's: ``pendula.design`` is this package, and
calling it calls :func:`pendula.design.optimize.design` (``pendula.design(spec)``), so that
``pendula.design.spec`` and the other modules stay reachable as attributes.
"""

from __future__ import annotations

import sys
import types
from typing import Any

__all__: list[str] = []


class _CallableModule(types.ModuleType):
    """This package, callable as :func:`pendula.design.optimize.design`."""

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        from .optimize import design

        return design(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
