"""Export a chain's linear model to python-control and scipy.signal (optional extras)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ..model.damping import Damping
from .poles import state_space

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain

__all__ = ["to_control", "to_scipy"]


def to_scipy(
    chain: Chain, output: str = "angle", mass: int | None = None, damping: Damping | None = None
) -> Any:
    """A :class:`scipy.signal.StateSpace` from the cart acceleration to ``output``."""
    from scipy.signal import StateSpace

    return StateSpace(*state_space(chain, output, mass, damping))


def to_control(
    chain: Chain, output: str = "angle", mass: int | None = None, damping: Damping | None = None
) -> Any:
    """A ``control.StateSpace`` from the cart acceleration (input ``"xdd"``) to ``output``.

    Needs the optional extra ``pendula[control]``.
    """
    from ..core.extras import require_extra

    require_extra("control", "pendula.to_control")
    import control

    A, B, C, D = state_space(chain, output, mass, damping)
    return control.ss(A, B, C, D, inputs=["xdd"], outputs=[output])
