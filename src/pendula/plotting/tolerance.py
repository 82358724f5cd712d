"""Figures of the tolerance analysis and of disorder: histograms, Lyapunov exponents and the
disorder gap map."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..core.units import unit_name
from ._common import axes, freq_label, shade_gaps, use_headless_backend

if TYPE_CHECKING:  # pragma: no cover
    from ..design.analysis.disorder import DisorderGapMap, LyapunovSpectrum
    from ..design.analysis.tolerance_result import ToleranceAnalysis

__all__ = ["plot_tolerance", "plot_lyapunov", "plot_disorder_gap_map"]


def _worst_hist(res: ToleranceAnalysis, ax: Any) -> None:
    w = res.worst_db[np.isfinite(res.worst_db)]
    if w.size:
        ax.hist(w, bins=min(60, max(10, w.size // 20)), color="C0", alpha=0.8)
    ax.axvline(res.nominal_worst_db, color="k", lw=1, label="nominal")
    if res.threshold_db is not None:
        y = res.yield_fraction or 0.0
        ax.axvline(res.threshold_db, color="C3", ls="--", lw=1, label=f"spec (yield {y:.1%})")
    bad = int(np.sum(~np.isfinite(res.worst_db)))
    title = f"worst level over {res.band[0]:g}-{res.band[1]:g} {unit_name(res.unit)}"
    if bad:
        title += f" ({bad} samples with a mode in the band)"
    ax.set_title(title, fontsize="small")
    ax.set_xlabel("worst payload acceleration / cart acceleration (dB)")
    ax.set_ylabel("samples")
    ax.legend(fontsize="small")


def plot_tolerance(res: ToleranceAnalysis, ax: Any = None) -> Any:
    """Histogram of the worst in-band level (on ``ax`` if given); without ``ax``, a second
    panel with histograms of the gap edges."""
    if ax is not None:
        fig, ax = axes(ax)
        _worst_hist(res, ax)
        return fig
    use_headless_backend()
    import matplotlib.pyplot as plt

    ngaps = res.gap_lower.shape[1]
    fig, axs = plt.subplots(1, 2 if ngaps else 1, figsize=(10 if ngaps else 5, 3.8), squeeze=False)
    _worst_hist(res, axs[0, 0])
    if ngaps:
        a = axs[0, 1]
        for j in range(ngaps):
            a.hist(res.gap_lower[:, j], bins=40, color="C0", alpha=0.7,
                   label="lower edge" if j == 0 else None)  # fmt: skip
            a.hist(res.gap_upper[:, j], bins=40, color="C3", alpha=0.7,
                   label="upper edge" if j == 0 else None)  # fmt: skip
        shade_gaps(a, [res.band], color="0.9", label="band")
        a.set_xlabel(freq_label(res.unit))
        a.set_ylabel("samples")
        a.set_title("gap edges (poles around each gap)", fontsize="small")
        a.legend(fontsize="small")
    fig.suptitle(
        f"{res.samples} samples, {res.distribution}: masses \u00b1{100 * res.mass_tol:.3g} %, "
        f"lengths \u00b1{100 * res.length_tol:.3g} %",
        fontsize="small",
    )
    fig.tight_layout()
    return fig


def plot_lyapunov(ls: LyapunovSpectrum, ax: Any = None) -> Any:
    """Lyapunov exponent per link of the (disordered) chain beside the periodic chain's
    attenuation per link; the periodic gaps shaded."""
    fig, ax = axes(ax, figsize=(6, 3.8))
    if ls.periodic_gamma is not None:
        gaps = []
        inside = ls.periodic_gamma > 0
        edges = np.flatnonzero(np.diff(inside.astype(int)))
        bounds: list[int] = [0, *(int(e) + 1 for e in edges), int(inside.size)]
        for a, b in zip(bounds[:-1], bounds[1:], strict=True):
            if inside[a]:
                gaps.append((ls.frequencies[a], ls.frequencies[b - 1]))
        shade_gaps(ax, gaps, label="periodic gap")
        ax.plot(ls.frequencies, ls.periodic_gamma, "k--", lw=1, label="periodic (complex bands)")
    ax.plot(ls.frequencies, ls.gamma, "C3", lw=1.2, label=ls.label or "Lyapunov exponent")
    if ls.perturbative is not None:
        ax.plot(ls.frequencies, ls.perturbative, "C0:", lw=1.2, label="weak-disorder theory")
    ax.set_yscale("log")
    ax.set_xlabel(freq_label(ls.unit))
    ax.set_ylabel("Lyapunov exponent (Np per link)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    return fig


def plot_disorder_gap_map(gm: DisorderGapMap, ax: Any = None) -> Any:
    """Lyapunov exponent per link against frequency and disorder strength (log colour), with
    the median gap edges of finite random chains."""
    fig, ax = axes(ax, figsize=(6, 4))
    with np.errstate(divide="ignore"):
        z = np.log10(np.maximum(gm.gamma, 1e-12))
    mesh = ax.pcolormesh(gm.frequencies, gm.strengths, z, shading="auto", cmap="magma")
    fig.colorbar(mesh, ax=ax, label="log10 Lyapunov exponent (Np/link)")
    for j in range(gm.edge_lower.shape[1]):
        ax.plot(gm.edge_lower[:, j], gm.strengths, "c-", lw=1,
                label="finite-chain gap edges (median)" if j == 0 else None)  # fmt: skip
        ax.plot(gm.edge_upper[:, j], gm.strengths, "c-", lw=1)
    ax.set_xlabel(freq_label(gm.unit))
    ax.set_ylabel(f"{gm.kind} disorder (relative)")
    if gm.edge_lower.shape[1]:
        ax.legend(fontsize="small", loc="upper right")
    fig.tight_layout()
    return fig
