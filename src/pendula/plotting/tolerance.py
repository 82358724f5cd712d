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
    from matplotlib.ticker import MaxNLocator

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
    ax.xaxis.set_major_locator(MaxNLocator(6))
    ax.set_ylabel("samples")
    ax.legend(fontsize="small")


def _edges_panel(res: ToleranceAnalysis, a: Any) -> None:
    """One row per gap: the gap between the median edges as a bar, each edge's samples as a
    strip of dots with its 5-95 % range as a whisker, the band shaded behind. (Histograms of
    both edges on one axis were one-pixel spikes far apart, and the upper edge of one gap
    fell left of the lower edge of the next.)"""
    rng = np.random.default_rng(0)  # the dots' vertical jitter only, not data
    ngaps = res.gap_lower.shape[1]
    shade_gaps(a, [res.band], color="0.9", label="band")
    for j in range(ngaps):
        lo, hi = res.gap_lower[:, j], res.gap_upper[:, j]
        ok = np.isfinite(lo) & np.isfinite(hi)
        if not ok.any():
            continue
        lo, hi = lo[ok], hi[ok]
        y = float(j)
        mlo, mhi = float(np.median(lo)), float(np.median(hi))
        a.barh(y, mhi - mlo, left=mlo, height=0.36, color="#f4a582", alpha=0.9, lw=0,
               label="gap between the median edges" if j == 0 else None)  # fmt: skip
        for edge, color, name in ((lo, "C0", "lower"), (hi, "C3", "upper")):
            jitter = y + 0.3 * (rng.random(edge.size) - 0.5)
            a.plot(edge, jitter, ".", ms=2, color=color, alpha=0.35,
                   label=f"{name} edge, each sample" if j == 0 else None)  # fmt: skip
            p5, med, p95 = np.percentile(edge, [5, 50, 95])
            is_last = j == 0 and name == "upper"
            a.errorbar(
                float(med), y, xerr=[[med - p5], [p95 - med]], fmt="|", color=color, ms=14,
                capsize=4, lw=1.4, label="median and 5-95 %" if is_last else None,
            )  # fmt: skip
            a.annotate(f"{med:.4g}", (float(med), y + 0.2), ha="center", va="bottom",
                       fontsize="x-small", color=color)  # fmt: skip
    a.set_yticks(range(ngaps), [f"gap {j + 1}" for j in range(ngaps)])
    a.set_ylim(-0.6, ngaps - 0.4)
    a.set_xlabel(freq_label(res.unit))
    a.set_title("gap edges (poles around each gap) over the samples", fontsize="small")
    # below the axes: inside, any place covered a gap row or the band
    a.legend(fontsize="x-small", loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)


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
        _edges_panel(res, axs[0, 1])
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
