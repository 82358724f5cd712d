"""Plots of band structures: dispersion, complex bands, gap maps and pole evolution."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..core.units import from_rad_s
from ._common import axes, freq_label, shade_gaps

if TYPE_CHECKING:  # pragma: no cover
    from ..lattice.bands import ComplexBands, Dispersion
    from ..lattice.maps import GapMap, PoleEvolution

__all__ = ["plot_dispersion", "plot_complex_bands", "plot_gap_map", "plot_pole_evolution"]


def plot_dispersion(
    d: Dispersion,
    ax: Any = None,
    unit: str = "Omega",
    style: str = "-",
    color: str = "C0",
    label: str = "Bloch (equivalent lattice)",
    shade: bool = True,
) -> Any:
    """Frequency against wavenumber per cell, gaps shaded."""
    fig, ax = axes(ax, figsize=(4.5, 4))
    y = from_rad_s(d.omega, unit, d.omega0)
    for j in range(y.shape[1]):
        ax.plot(d.beta / np.pi, y[:, j], style, color=color, label=label if j == 0 else None)
    if shade:
        shade_gaps(ax, d.gaps.in_unit(unit), vertical=False)
    ax.set_xlim(0, 1)
    ax.set_xlabel(r"wavenumber per cell $\beta/\pi$")
    ax.set_ylabel(freq_label(unit))
    ax.set_ylim(bottom=0)
    ax.legend(fontsize="small", loc="lower right")
    fig.tight_layout()
    return fig


def plot_complex_bands(cb: ComplexBands, ax: Any = None, ncells: int | None = None) -> Any:
    """Attenuation per cell (or predicted isolation of ``ncells`` cells) against frequency."""
    fig, ax = axes(ax, figsize=(5, 3.5))
    if ncells:
        ax.plot(cb.frequencies, cb.isolation_db(ncells), color="C3")
        ax.set_ylabel(f"predicted attenuation, {ncells} cells (dB)")
    else:
        ax.plot(cb.frequencies, cb.alpha, color="C3")
        ax.set_ylabel("attenuation per cell (Np)")
    ax.set_xlabel(freq_label(cb.unit))
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def plot_gap_map(gm: GapMap, ax: Any = None, unit: str = "Omega") -> Any:
    """Gap edges against the swept parameter, the gaps filled."""
    fig, ax = axes(ax, figsize=(5, 4))
    lo = from_rad_s(gm.lower, unit, gm.omega0)
    hi = from_rad_s(gm.upper, unit, gm.omega0)
    for j in range(lo.shape[1]):
        ax.fill_between(
            gm.values, lo[:, j], hi[:, j], color="0.8", label="band gap" if j == 0 else None
        )
        ax.plot(gm.values, lo[:, j], "C0-", lw=1)
        ax.plot(gm.values, hi[:, j], "C3-", lw=1)
    ax.set_xlabel(gm.parameter)
    ax.set_ylabel(freq_label(unit))
    if gm.log:
        ax.set_xscale("log")
    ax.legend(fontsize="small")
    fig.tight_layout()
    return fig


def plot_pole_evolution(pe: PoleEvolution, ax: Any = None) -> Any:
    """Normalised poles against the payload ratio (the paper's Figure 5b), with the
    large-payload gap edges dashed."""
    fig, ax = axes(ax, figsize=(5, 4))
    for j in range(pe.Omega.shape[1]):
        ax.plot(pe.rho, pe.Omega[:, j], color="C0", lw=0.8)
    for lo, hi in pe.limit_gaps:
        ax.axhline(lo, color="k", ls="--", lw=0.8)
        ax.axhline(hi, color="k", ls="--", lw=0.8)
    ax.set_xscale("log")
    ax.set_xlabel(r"payload ratio $\varrho$")
    ax.set_ylabel(r"$\Omega_i=\omega_i/\omega_0$")
    fig.tight_layout()
    return fig
