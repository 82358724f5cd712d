"""Plots of the infinite chain's nonlinear Bloch waves: the weakly nonlinear shift, the
amplitude-dependent dispersion and the gap edges against amplitude."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from ._common import axes, freq_label, line_colors

if TYPE_CHECKING:  # pragma: no cover
    from ..nonlinear.bloch import BlochGapEdges, NonlinearDispersion, WeakBlochDispersion

__all__ = ["plot_weak_bloch", "plot_nonlinear_dispersion", "plot_bloch_gap_edges"]


def plot_weak_bloch(w: WeakBlochDispersion, ax: Any = None) -> Any:
    """``c(k) / omega_0(k)`` against ``k`` (symmetric log scale). Returns the figure."""
    fig, ax = axes(ax, figsize=(5.5, 4))
    ax.plot(w.wavenumbers, w.relative_shift, "-")
    ax.set_yscale("symlog", linthresh=0.1)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("k, rad per cell")
    ax.set_ylabel("c / omega_0, per rad^2")
    ax.set_title(f"weakly nonlinear shift, branch {w.branch}")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def plot_nonlinear_dispersion(d: NonlinearDispersion, ax: Any = None) -> Any:
    """Frequency against ``k``, one line per amplitude, the linear branch dashed."""
    fig, ax = axes(ax, figsize=(5.5, 4))
    scale = d.frequencies[0] / d.omega[0]  # the unit's factor
    ax.plot(d.wavenumbers, d.linear_omega * scale, "k--", lw=1, label="linear")
    for a, f, col in zip(d.amplitudes, d.frequencies, line_colors(d.amplitudes.size),
                         strict=True):  # fmt: skip
        ax.plot(d.wavenumbers, f, color=col, label=f"A = {a:.3g} rad")
    ax.set_xlabel("k, rad per cell")
    ax.set_ylabel(freq_label(d.unit))
    ax.set_title(f"nonlinear Bloch dispersion, branch {d.branch}")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_bloch_gap_edges(e: BlochGapEdges, ax: Any = None) -> Any:
    """The Bloch gap's lower edge against amplitude, with its weakly nonlinear line
    ``omega_e - 2 sqrt(alpha C) A``. Returns the figure."""
    fig, ax = axes(ax, figsize=(5.5, 4))
    a = e.amplitudes
    scale = e.frequencies[0] / e.lower[0]  # the unit's factor
    ax.semilogx(a, e.frequencies, "o-", ms=3, label="lower edge (max over k)")
    ax.semilogx(a, (e.linear[0] + e.lower_slope * a) * scale, "k:", label="w_e - 2 sqrt(alpha C) A")
    ax.set_xlabel("amplitude of the rod angle, rad")
    ax.set_ylabel(freq_label(e.unit))
    ax.set_title(f"Bloch gap {e.gap}: lower edge against amplitude")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig
