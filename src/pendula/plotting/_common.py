"""Shared plotting helpers (internal)."""

from __future__ import annotations

from typing import Any

__all__ = [
    "axes",
    "freq_label",
    "shade_gaps",
    "use_headless_backend",
    "line_colors",
    "place_legend",
    "MANY",
]

#: Above this many lines, colours come from a colormap and the legend goes outside.
MANY = 10

_LABELS = {
    "rad/s": r"$\omega$ (rad/s)",
    "hz": "frequency (Hz)",
    "Omega": r"$\Omega=\omega/\omega_0$",
}


def use_headless_backend() -> None:
    """Select the Agg backend when no display is available (before pyplot is imported)."""
    import os
    import sys

    if "matplotlib.pyplot" not in sys.modules and not os.environ.get("DISPLAY"):
        import matplotlib

        matplotlib.use("Agg")


def axes(ax: Any = None, **fig_kw: Any) -> tuple[Any, Any]:
    """Return ``(figure, axes)``: the given axes' figure, or a new figure."""
    if ax is not None:
        return ax.figure, ax
    use_headless_backend()
    import matplotlib.pyplot as plt

    fig, new_ax = plt.subplots(**fig_kw)
    return fig, new_ax


def freq_label(unit: str) -> str:
    """Axis label for a frequency unit."""
    return _LABELS.get(unit, unit)


def shade_gaps(
    ax: Any, gaps: Any, *, vertical: bool = True, color: str = "0.85", label: str = "band gap"
) -> None:
    """Shade (low, high) frequency intervals on an axes."""
    for i, (lo, hi) in enumerate(gaps):
        kw = {"color": color, "zorder": 0, "label": label if i == 0 else None, "lw": 0}
        if vertical:
            ax.axvspan(lo, hi, **kw)
        else:
            ax.axhspan(lo, hi, **kw)


def line_colors(count: int) -> list[Any]:
    """Distinct colours for ``count`` lines: the default cycle up to :data:`MANY`, beyond
    that evenly spaced along the viridis colormap."""
    if count <= MANY:
        return [f"C{j}" for j in range(count)]
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    return [cmap(x) for x in [j / (count - 1) for j in range(count)]]


def place_legend(ax: Any, count: int, **kw: Any) -> None:
    """A legend inside the axes for a few entries; outside on the right (in columns of at
    most 25) for more than :data:`MANY`."""
    if count > MANY:
        ncol = -(-count // 25)
        ax.legend(
            loc="upper left",
            bbox_to_anchor=(1.01, 1.0),
            fontsize="x-small",
            ncol=ncol,
            borderaxespad=0.0,
            **kw,
        )
    else:
        ax.legend(fontsize="small", **kw)
