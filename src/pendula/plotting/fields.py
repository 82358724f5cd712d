"""Plots of steady-state fields: the chain's deflected shape."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ._common import axes, freq_label

if TYPE_CHECKING:  # pragma: no cover
    from ..frequency.fields import SteadyState

__all__ = ["plot_field"]


def plot_field(
    field: SteadyState, ax: Any = None, scale: float | None = None, title: str | None = None
) -> Any:
    """Deflected shape: absolute horizontal amplitude (real part, in phase with the cart)
    against depth, the rest shape dashed. The amplitude is drawn scaled so the largest is
    ``scale`` times the chain's length (default 0.15); the horizontal axis is labelled in
    the true amplitude ``Re X_i / x`` (per unit cart displacement)."""
    fig, ax = axes(ax, figsize=(2.6, 5))
    X = np.concatenate(([1.0 + 0j], field.positions))
    depth = np.concatenate(([0.0], np.cumsum(field.lengths)))
    amp = np.real(X)
    s = (scale if scale is not None else 0.15) * depth[-1] / max(np.abs(amp).max(), 1e-300)
    ax.plot(np.zeros_like(depth), -depth, "--", color="0.6", lw=0.8)
    ax.plot(s * amp, -depth, "-", color="C0", lw=1.2)
    ax.plot(s * amp[1:], -depth[1:], "o", color="C0", ms=3.5)
    ax.plot([s * amp[0]], [0.0], "s", color="k", ms=7)
    ax.plot([s * amp[-1]], [-depth[-1]], "o", color="C3", ms=8)
    from matplotlib.ticker import FuncFormatter, MaxNLocator

    # drawn scaled to the chain's length; the ticks read the true amplitude X_i / x
    ax.xaxis.set_major_locator(MaxNLocator(3, symmetric=True))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda val, _pos: f"{val / s:.2g}"))
    ax.set_xlabel(r"Re $X_i/x$ (absolute)")
    ax.set_ylabel("height (m)")
    unit = freq_label(field.unit)
    ax.set_title(title or f"{unit.split('(')[0].strip()} = {field.frequency:.3g}", fontsize=10)
    ax.set_xlim(-0.3 * depth[-1], 0.3 * depth[-1])
    fig.tight_layout()
    return fig
