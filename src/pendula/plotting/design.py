"""Plot of a designed chain: its FRF beside the trivial answers, the band shaded."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ._common import axes, freq_label

if TYPE_CHECKING:  # pragma: no cover
    from ..design.result import Design

__all__ = ["plot_design"]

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
