"""Plots of the 2D-FFT dispersion contours."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ._common import axes

if TYPE_CHECKING:  # pragma: no cover
    from ..time.fft2d import SpectralDispersion

__all__ = ["plot_spectral"]


def plot_spectral(
    sd: SpectralDispersion, ax: Any = None, omega_max: float | None = None, levels: int = 8
) -> Any:
    """Filled contours of ``|U|`` in dB (top 40 dB) against beta/pi and Omega, with the
    analytic branches of the equivalent lattice dashed."""
    fig, ax = axes(ax, figsize=(4.5, 4))
    top = float(np.nanmax(sd.branches)) * 1.2 if omega_max is None else omega_max
    sel = sd.Omega <= top
    mag = sd.magnitude[sel]
    db = 20 * np.log10(mag / mag.max() + 1e-12)
    cs = ax.contourf(
        sd.beta / np.pi,
        sd.Omega[sel],
        db,
        levels=np.linspace(-40, 0, levels + 1),
        cmap="viridis",
        extend="min",
    )
    for j in range(sd.branches.shape[1]):
        ax.plot(
            sd.beta / np.pi,
            sd.branches[:, j],
            "k--",
            lw=1.2,
            label="equivalent lattice" if j == 0 else None,
        )
    fig.colorbar(cs, ax=ax, label=r"$|U(\beta,\Omega)|$ (dB)")
    ax.set_xlabel(r"wavenumber per cell $\beta/\pi$")
    ax.set_ylabel(r"$\Omega=\omega/\omega_0$")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, top)
    ax.legend(fontsize="small", loc="lower right")
    fig.tight_layout()
    return fig
