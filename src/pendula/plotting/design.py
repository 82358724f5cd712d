"""Plots of a designed chain (its FRF beside the trivial answers, the band shaded) and of a
trade-off front of designs against a budget."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ._common import axes, freq_label

if TYPE_CHECKING:  # pragma: no cover
    from ..design.pareto import ParetoFront
    from ..design.result import Design

__all__ = ["plot_design", "plot_pareto"]

_STYLE = {
    "design": {"color": "C0", "lw": 2.0},
    "best periodic": {"color": "C1", "lw": 1.2},
    "uniform": {"color": "C2", "lw": 1.0, "ls": "--"},
    "single pendulum": {"color": "0.3", "lw": 1.0, "ls": ":"},
}


def plot_design(design: Design, ax: Any = None) -> Any:
    """The level (dB) of the spec's output against frequency for the design, the best
    periodic chain of the grid, the uniform chain and the single pendulum of the same total
    length and mass; the band shaded and the design's worst level marked. Returns the
    figure."""
    fig, ax = axes(ax, figsize=(7, 4))
    f, curves = design.curves()
    for label, db in curves.items():
        ax.plot(f, db, label=label, **_STYLE.get(label, {}))
    s = design.spec
    ax.axvspan(*s.band, color="C3", alpha=0.12, label="band to isolate")
    ax.plot([design.worst_frequency], [design.worst_db], "o", color="C3", ms=5,
            label=f"worst {design.worst_db:.1f} dB")  # fmt: skip
    ax.set_xscale("log")
    ax.set_xlabel(freq_label(s.unit))
    ax.set_ylabel("acceleration over the cart's (dB)")
    ax.set_title(
        f"{design.chain.n}-link design: {design.over_single_db:+.1f} dB over the single pendulum"
    )
    ax.legend(fontsize="small")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    return fig


def plot_pareto(front: ParetoFront, ax: Any = None) -> Any:
    """Worst in-band level of the design at each budget, and of the single pendulum of the
    hook height and the same mass; dominated points (the optimiser's misses) hollow, points
    no better than their single pendulum crossed in red. Returns the figure."""
    import numpy as np

    fig, ax = axes(ax, figsize=(6, 4))
    x, y = front.values, front.worst_db
    ok = np.isfinite(y)
    ax.plot(x[ok], front.single_db[ok], "s:", color="0.3", ms=4,
            label="single pendulum, hook height and same mass")  # fmt: skip
    good = ok & ~front.dominated
    ax.plot(x[good], y[good], "o-", color="C0", label="design")
    if np.any(front.dominated):
        ax.plot(x[front.dominated], y[front.dominated], "o", mfc="none", color="C0",
                label="dominated (optimiser's miss)")  # fmt: skip
    beats = front.beats_single if front.beats_single.size == x.size else np.ones(x.size, bool)
    flagged = ok & ~beats
    if np.any(flagged):
        ax.plot(x[flagged], y[flagged], "x", color="C3", ms=9, mew=2,
                label="no better than its single pendulum")  # fmt: skip
    for xi in x[~ok]:
        ax.axvline(xi, color="C3", alpha=0.3, lw=1)
    if np.any(~ok):
        ax.plot([], [], color="C3", alpha=0.3, label="infeasible")
    s = front.spec
    ax.set_xlabel(f"{front.over.replace('_', ' ')} limit ({front.unit})")
    ax.set_ylabel("worst level over the band (dB)")
    ax.set_title(f"isolation of {s.band[0]:g}-{s.band[1]:g} {s.unit_label} against the budget",
                 fontsize="medium")  # fmt: skip
    ax.legend(fontsize="small")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig
