"""A schematic of an equivalent lattice's first cells."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ._common import axes

if TYPE_CHECKING:  # pragma: no cover
    from ..lattice.equivalent import EquivalentLattice

__all__ = ["plot_lattice"]


def plot_lattice(lat: EquivalentLattice, ax: Any = None, cells: int = 3) -> Any:
    """Masses as circles (area ~ mass), springs labelled with their value over
    ``m omega0^2``, foundation springs drawn to the ground."""
    fig, ax = axes(ax, figsize=(7, 2.4))
    p = lat.period
    count = min(lat.masses.size, max(p * cells, 2))
    m = lat.nd("masses")[:count]
    k = lat.nd("springs")[: count - 1]
    f = lat.nd("foundation")[:count]
    x = np.arange(count, dtype=float)
    for i in range(count - 1):
        ax.plot([x[i], x[i + 1]], [0, 0], color="C0" if k[i] >= 0 else "C3", lw=1.5)
        ax.text((x[i] + x[i + 1]) / 2, 0.12, f"{k[i]:.3g}", ha="center", fontsize=8)
    for i in range(count):
        if abs(f[i]) > 1e-9:
            ax.plot([x[i], x[i]], [0, -0.6], color="C0" if f[i] > 0 else "C3", lw=1.2)
            ax.text(x[i] + 0.05, -0.45, f"{f[i]:.3g}", fontsize=7)
        ax.scatter([x[i]], [0], s=120 * np.sqrt(m[i] / m.max()), color="0.3", zorder=3)
    ax.plot([x[0] - 0.3, x[-1] + 0.3], [-0.65, -0.65], color="k", lw=2)
    ax.set_title(f"{lat.classification} (springs / m$\\omega_0^2$; red: negative)", fontsize=9)
    ax.axis("off")
    ax.set_ylim(-0.8, 0.4)
    fig.tight_layout()
    return fig
