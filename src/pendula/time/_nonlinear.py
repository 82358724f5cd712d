"""Lazy access to the compiled O(n) kernels of the full nonlinear equations (internal);
the equations are described in :mod:`pendula.time._nonlinear_jit`, imported on first use."""

from __future__ import annotations

from functools import cache
from typing import Any

__all__ = ["kernels"]


@cache
def kernels() -> dict[str, Any]:
    """The compiled kernels ``rhs``, ``rhs_alloc`` and ``rk4`` (see :mod:`._nonlinear_jit`)."""
    from . import _nonlinear_jit as k

    return {"rhs": k.rhs, "rhs_alloc": k.rhs_alloc, "rk4": k.rk4}
