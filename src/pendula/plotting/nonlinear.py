"""Plots of nonlinear steady states: responses at several amplitudes (unstable parts
dashed, folds marked), backbone curves and the isolation limit's search."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ._common import axes, freq_label, line_colors

if TYPE_CHECKING:  # pragma: no cover
    from ..nonlinear.amplitude import AmplitudeResponse
    from ..nonlinear.backbone import Backbone
    from ..nonlinear.bloch import BlochGapEdges
    from ..nonlinear.isolation import IsolationLimit
    from ..nonlinear.response import NonlinearResponse

__all__ = [
    "plot_nonlinear_response",
    "plot_amplitude_response",
    "plot_backbone",
    "plot_isolation_limit",
    "plot_gap_edges",
]


def _runs(mask: np.ndarray) -> list[slice]:
    """Maximal runs of equal values of ``mask`` (as slices overlapping by one point, so the
    pieces of a curve join)."""
    cuts = np.flatnonzero(mask[1:] != mask[:-1]) + 1
    edges = [0, *cuts.tolist(), mask.size]
    return [slice(max(a - 1, 0), b) for a, b in zip(edges[:-1], edges[1:], strict=True)]


def plot_nonlinear_response(resp: NonlinearResponse, ax: Any = None, total: bool = True) -> Any:
    """Level (dB) against frequency, one colour per amplitude; where the stability is
    known, unstable stretches dashed; folds marked with a cross. Returns the figure."""
    fig, ax = axes(ax, figsize=(6.5, 4))
    colors = line_colors(len(resp.branches))
    for b, col in zip(resp.branches, colors, strict=True):
        y = b.total_db if total else b.fundamental_db
        lab = f"A = {b.amplitude:.3g} m"
        if b.stability_known:
            for k, sl in enumerate(_runs(b.stable)):
                st = bool(b.stable[sl.stop - 1])
                ax.plot(b.frequencies[sl], y[sl], color=col, ls="-" if st else "--",
                        label=lab if k == 0 else None)  # fmt: skip
        else:
            ax.plot(b.frequencies, y, color=col, label=lab)
        if b.folds.size:
            ax.plot(b.frequencies[b.folds], y[b.folds], "x", color=col, ms=7)
    ax.set_xlabel(freq_label(resp.unit))
    what = "total" if total else "fundamental"
    ax.set_ylabel(f"payload {resp.output} / cart ({what}), dB")
    ax.set_title("nonlinear response (dashed: unstable, x: fold)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_amplitude_response(resp: AmplitudeResponse, ax: Any = None, total: bool = True) -> Any:
    """Level (dB) against the cart's amplitude (log scale); where the stability is known,
    unstable stretches dashed; folds marked with a cross. Returns the figure."""
    fig, ax = axes(ax, figsize=(6, 4))
    y = resp.total_db if total else resp.fundamental_db
    a = resp.amplitudes
    if resp.stability_known:
        for sl in _runs(resp.stable):
            st = bool(resp.stable[sl.stop - 1])
            ax.semilogx(a[sl], y[sl], color="C0", ls="-" if st else "--")
    else:
        ax.semilogx(a, y, color="C0")
    if resp.folds.size:
        ax.plot(a[resp.folds], y[resp.folds], "x", color="C3", ms=7, label="fold")
        ax.legend(fontsize=8)
    ax.set_xlabel("cart amplitude, m")
    what = "total" if total else "fundamental"
    ax.set_ylabel(f"payload {resp.output} / cart ({what}), dB")
    ax.set_title(f"at {resp.frequency:.4g} {resp.unit} (dashed: unstable, x: fold)")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def plot_backbone(bb: Backbone, ax: Any = None) -> Any:
    """Frequency of free oscillation against amplitude. Returns the figure."""
    fig, ax = axes(ax, figsize=(5.5, 4))
    ax.plot(bb.frequencies, bb.amplitudes, "o-", ms=3)
    ax.set_xlabel(freq_label(bb.unit))
    ax.set_ylabel(f"amplitude of link {bb.reference}, rad")
    ax.set_title(f"backbone of mode {bb.mode}")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def plot_isolation_limit(lim: IsolationLimit, ax: Any = None) -> Any:
    """Worst level in the band against the cart's amplitude, with the threshold and the
    limit. Returns the figure."""
    fig, ax = axes(ax, figsize=(5.5, 4))
    order = np.argsort(lim.tried)
    ax.semilogx(lim.tried[order], lim.worst_db[order], "o-", ms=3, label="worst level in band")
    ax.axhline(lim.threshold_db, color="k", ls=":", label=f"{lim.threshold_db:g} dB")
    if lim.amplitude > 0:
        ax.axvline(lim.amplitude, color="C3", ls="--", label=f"limit {lim.amplitude:.3g} m")
    ax.set_xlabel("cart amplitude, m")
    ax.set_ylabel(f"payload {lim.output} / cart, dB")
    ax.set_title(f"isolation over {lim.band[0]:g}-{lim.band[1]:g} {lim.unit}")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_gap_edges(
    low: Backbone, high: Backbone, bloch: BlochGapEdges | None = None, ax: Any = None
) -> Any:
    """The finite chain's gap edges against amplitude (the backbones of the modes on either
    side of the gap, the gap between them shaded) and, if given, the infinite chain's Bloch
    lower edge and linear upper edge. Returns the figure."""
    fig, ax = axes(ax, figsize=(6, 4))
    ax.fill_between(low.amplitudes, low.frequencies, high.frequencies, color="0.88",
                    label="gap of the finite chain")  # fmt: skip
    ax.semilogx(low.amplitudes, low.frequencies, "o-", ms=3, label=f"mode {low.mode} (lower edge)")
    ax.semilogx(high.amplitudes, high.frequencies, "s-", ms=3,
                label=f"mode {high.mode} (upper edge)")  # fmt: skip
    if bloch is not None:
        scale = bloch.frequencies[0] / bloch.lower[0]
        ax.semilogx(bloch.amplitudes, bloch.frequencies, "k--", lw=1,
                    label="infinite chain: Bloch lower edge")  # fmt: skip
        ax.axhline(bloch.linear[1] * scale, color="k", ls=":", lw=1,
                   label="infinite chain: linear upper edge")  # fmt: skip
    ax.set_xlabel("largest link angle, rad")
    ax.set_ylabel(freq_label(low.unit))
    ax.set_title("gap edges against amplitude")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    return fig
