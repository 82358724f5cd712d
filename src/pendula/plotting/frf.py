"""Plots of frequency responses (the paper's FRF panels)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..core.units import check_unit, from_rad_s
from ._common import MANY, axes, freq_label, line_colors, place_legend, shade_gaps

if TYPE_CHECKING:  # pragma: no cover
    from ..frequency.frf import FrequencyResponse

__all__ = ["plot_frf", "masked_db", "FLOOR"]

#: Magnitudes below this fraction of the largest (300 dB down) are round-off, not response:
#: they are left out of the plots instead of drawing a jagged floor.
FLOOR = 1e-15


def masked_db(magnitude: Any, floor: float = FLOOR) -> np.ndarray:
    """``20 log10 |h|`` with NaN (a gap in the line) where ``|h|`` is below ``floor`` times
    the largest finite magnitude of the array, or is zero.

    >>> masked_db(np.array([1.0, 1e-3, 1e-17])).tolist()
    [0.0, -60.0, nan]
    """
    mag = np.abs(np.asarray(magnitude))
    finite = mag[np.isfinite(mag)]
    top = float(finite.max()) if finite.size else 0.0
    out = np.full(mag.shape, np.nan)
    keep = np.isfinite(mag) & (mag > floor * top) & (mag > 0)
    out[keep] = 20 * np.log10(mag[keep])
    return out


def _on_the_floor(magnitude: Any, db: np.ndarray, floor: float) -> tuple[np.ndarray, float | None]:
    """``db`` with the finite magnitudes below ``floor`` times the peak set to the floor's
    level, and that level (None when nothing is below it)."""
    mag = np.abs(np.asarray(magnitude))
    finite = mag[np.isfinite(mag)]
    top = float(finite.max()) if finite.size else 0.0
    if top <= 0:
        return db, None
    below = np.isfinite(mag) & (mag <= floor * top)
    if not below.any():
        return db, None
    level = float(20 * np.log10(floor * top))
    out = np.where(below, level, db)
    return out, level


def plot_frf(
    frf: FrequencyResponse,
    ax: Any = None,
    unit: str | None = None,
    gaps: Any = None,
    label: str | None = None,
    floor: float = FLOOR,
    **line_kw: Any,
) -> Any:
    """Magnitude (dB) against frequency in ``unit`` ("hz", "rad/s" or "Omega"; default the
    response's own); ``gaps`` (rad/s pairs) shaded. Values more than ``floor`` below the
    peak (numerical round-off) are not drawn. More than 10 masses get colours from a
    colormap and a legend outside the axes. Returns the figure."""
    count = frf.masses.size
    fig, ax = axes(ax, figsize=(7.5, 3.8) if count > MANY else (6, 3.8))
    unit = check_unit(unit or frf.unit)
    x = frf.in_unit(unit)
    db = masked_db(frf.response, floor)
    # below the floor the response is round-off: drawn along the floor, which is marked, so
    # that the line covers the whole axis instead of stopping short of it
    db, floor_db = _on_the_floor(frf.response, db, floor)
    colors = line_colors(count) if "color" not in line_kw else [line_kw.pop("color")] * count
    for j, mass in enumerate(frf.masses):
        lab = label if label is not None else frf.label
        if count > 1:
            lab = f"{lab} mass {mass}" if lab and count <= MANY else f"mass {mass}"
        ax.plot(x, db[:, j], label=lab, color=colors[j], **line_kw)
    if floor_db is not None:
        ax.axhline(floor_db, color="0.45", ls=":", lw=1.0, label="_display floor")
        ax.text(0.99, floor_db, f"display floor: {-20 * np.log10(floor):.0f} dB below the peak "
                "(round-off) ", transform=ax.get_yaxis_transform(), ha="right", va="bottom",
                fontsize="x-small", color="0.35", gid="display floor")  # fmt: skip
    gap_list = gaps if gaps is not None else frf.gaps
    if gap_list:
        shade_gaps(
            ax,
            [tuple(from_rad_s(np.asarray(g), unit, frf.omega0)) for g in gap_list],
            label="band gap (lattice)",
        )
    ax.set_xlabel(freq_label(unit))
    what = {
        "angle": r"$\phi$",
        "offset": "$u$",
        "position": "$X$",
        "acceleration": r"$\ddot X/\ddot x$",
    }[frf.output]
    if frf.output == "acceleration":
        ax.set_ylabel(f"|{what}|, ratio of the accelerations (dB)")
    else:
        ax.set_ylabel(f"|{what}| per cart {frf.input} (dB re {frf.response_unit})")
    ax.set_xlim(x[0], x[-1])
    ax.grid(True, alpha=0.3)
    place_legend(ax, count + (1 if gap_list else 0))
    fig.tight_layout()
    return fig
