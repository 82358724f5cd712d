"""How much a drawing of the chain exaggerates its motion, and how big its masses are drawn.

Small vibrations of a long chain are invisible at true scale (a millimetre of cart motion on
a 15 m chain is a tenth of a pixel). The animations multiply the displacements by a round
factor so that the largest one is a visible fraction of the chain's length, and print the
factor on the frame. Pure NumPy: no plotting library is imported here.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from ..core.errors import ParameterError

__all__ = ["VISIBLE_FRACTION", "auto_scale", "resolve_scale", "scale_label", "marker_areas"]

#: The largest drawn displacement, as a fraction of the chain's length, that the automatic
#: exaggeration aims at.
VISIBLE_FRACTION = 0.1


def _round_down(x: float) -> float:
    """The largest of 1, 2, 5 times a power of ten not above ``x`` (``x >= 1``)."""
    power = 10.0 ** math.floor(math.log10(x))
    for step in (5.0, 2.0, 1.0):
        if step * power <= x * (1 + 1e-12):
            return step * power
    return power  # pragma: no cover - step 1 always fits


def auto_scale(largest: float, length: float, fraction: float = VISIBLE_FRACTION) -> float:
    """A round factor (1, 2, 5 x 10^k) at most ``fraction * length / largest``, and 1 when
    the motion is already that large or there is none: true scale is never shrunk.

    >>> auto_scale(1e-3, 15.0), auto_scale(2.0, 15.0), auto_scale(0.0, 15.0)
    (1000.0, 1.0, 1.0)
    """
    if not (np.isfinite(largest) and largest > 0 and length > 0):
        return 1.0
    want = fraction * length / largest
    return 1.0 if want <= 1.0 else _round_down(want)


def resolve_scale(scale: float | str | None, largest: float, length: float) -> float:
    """``scale`` as a number: ``None`` or ``"auto"`` picks :func:`auto_scale`; a number must
    be positive and finite (1 = true scale)."""
    if scale is None or (isinstance(scale, str) and scale.strip().lower() == "auto"):
        return auto_scale(largest, length)
    try:
        value = float(scale)
    except (TypeError, ValueError):
        raise ParameterError("scale", "'auto' or a number > 0 (1 = true scale)", scale) from None
    if not (np.isfinite(value) and value > 0):
        raise ParameterError("scale", "'auto' or a number > 0 (1 = true scale)", scale)
    return value


def scale_label(scale: float) -> str:
    """The factor as printed on a frame.

    >>> scale_label(2000.0), scale_label(1.0), scale_label(2.5)
    ('motion x 2000', 'true scale', 'motion x 2.5')
    """
    return "true scale" if scale == 1 else f"motion x {scale:g}"


def marker_areas(
    masses: ArrayLike, largest_area: float = 160.0, smallest: float = 3.0
) -> np.ndarray:
    """Marker areas (points^2, Matplotlib's ``s``) proportional to ``masses``: the heaviest
    gets ``largest_area``, none less than ``smallest`` so that a light bob stays visible.

    >>> marker_areas([5.0, 5.0, 100.0]).tolist()
    [8.0, 8.0, 160.0]
    """
    m = np.abs(np.asarray(masses, dtype=float))
    top = float(m.max()) if m.size else 0.0
    if top <= 0:
        return np.full(m.shape, largest_area)
    return np.maximum(largest_area * m / top, smallest)
