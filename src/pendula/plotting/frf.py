"""Plots of frequency responses (the paper's FRF panels)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..core.units import from_rad_s
from ._common import axes, freq_label, shade_gaps

if TYPE_CHECKING:  # pragma: no cover
    from ..frequency.frf import FrequencyResponse

__all__ = ["plot_frf"]


def plot_frf(
    frf: FrequencyResponse,
    ax: Any = None,
    unit: str | None = None,
    gaps: Any = None,
    label: str | None = None,
    **line_kw: Any,
) -> Any:
    """Magnitude (dB) against frequency; ``gaps`` (rad/s pairs) shaded. Returns the figure."""
    fig, ax = axes(ax, figsize=(6, 3.8))
    unit = unit or frf.unit
    x = frf.in_unit(unit)
    db = frf.db
    for j, mass in enumerate(frf.masses):
        lab = label if label is not None else frf.label
        if frf.masses.size > 1:
            lab = f"{lab} mass {mass}" if lab else f"mass {mass}"
        ax.plot(x, db[:, j], label=lab, **line_kw)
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
        ax.set_ylabel(f"|{what}| (dB)")
    else:
        ax.set_ylabel(f"|{what}| per cart {frf.input} (dB re {frf.response_unit})")
    ax.set_xlim(x[0], x[-1])
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    return fig
