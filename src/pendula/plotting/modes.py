"""Plots of natural frequencies: pole charts and mode shapes."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..core.units import from_rad_s
from ._common import axes, freq_label, shade_gaps

if TYPE_CHECKING:  # pragma: no cover
    from ..spectrum.modes import Modes

__all__ = ["plot_modes", "plot_pole_chart", "plot_mode_stems"]


def plot_pole_chart(
    ax: Any, poles: Any, unit_scale: float, *, label: str, marker: str = "x", **kw: Any
) -> None:
    """Draw poles (complex, rad/s) in the s plane, both axes divided by ``unit_scale``."""
    p = np.asarray(poles) / unit_scale
    ax.plot(p.real, p.imag, marker, ls="none", label=label, **kw)
    ax.axvline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel(r"Re$(s)$")
    ax.set_ylabel(r"Im$(s)$")


def plot_modes(modes: Modes, ax: Any = None, unit: str = "Omega", shapes: int = 0) -> Any:
    """Pole chart of ``modes`` and optionally the first ``shapes`` mode shapes."""
    shape_ax: Any = None
    if shapes and modes.offsets is not None and ax is None:
        fig, axs = axes(None, ncols=2, figsize=(9, 4.5))
        pole_ax, shape_ax = axs[0], axs[1]
    elif shapes and modes.offsets is not None:
        # one axes given: the pole chart goes there and the shapes are not drawn
        fig, pole_ax = ax.figure, ax
    else:
        fig, pole_ax = axes(ax, figsize=(4, 5))
    scale = {"Omega": modes.omega0, "hz": 2 * np.pi, "rad/s": 1.0}[unit]
    plot_pole_chart(pole_ax, modes.poles, scale, label="poles", color="C0")
    pole_ax.set_ylim(bottom=0.0)
    pole_ax.set_ylabel(f"Im(s): {freq_label(unit)}")
    pole_ax.set_title(f"{len(modes)} natural frequencies")
    if shape_ax is not None and modes.offsets is not None:
        u = modes.offsets[:shapes]
        depth = np.arange(1, u.shape[1] + 1)
        f = from_rad_s(modes.omega[:shapes], unit, modes.omega0)
        for j in range(u.shape[0]):
            amp = u[j] / max(np.abs(u[j]).max(), 1e-300)
            shape_ax.plot(amp, depth, "o-", ms=3, label=f"{f[j]:.3g}")
        shape_ax.invert_yaxis()
        shape_ax.set_xlabel("horizontal offset (normalised)")
        shape_ax.set_ylabel("mass index (1 = top)")
        shape_ax.legend(title=freq_label(unit), fontsize="small")
    fig.tight_layout()
    return fig


def plot_mode_stems(modes: Modes, ax: Any = None, unit: str = "hz", gaps: Any = None) -> Any:
    """The natural frequencies in ``unit`` ("hz", "rad/s", "Omega") as stems against the mode
    number, with ``gaps`` ((low, high) pairs, rad/s) shaded across: a band gap shows as the
    jump between two consecutive modes. (An undamped chain's poles all lie on Re s = 0, so
    a pole chart shows one vertical line of crosses.) Returns the figure."""
    fig, ax = axes(ax, figsize=(6, 3.8))
    f = np.asarray(from_rad_s(modes.omega, unit, modes.omega0), dtype=float)
    number = np.arange(1, f.size + 1)
    if f.size <= 200:
        ax.stem(number, f, basefmt=" ", label="natural frequency")
    else:
        ax.plot(number, f, ".", ms=2, label="natural frequency")
    if gaps:
        shade_gaps(
            ax,
            [tuple(from_rad_s(np.asarray(g), unit, modes.omega0)) for g in gaps],
            vertical=False,
            color="#f4a582",
            label="band gap (lattice)",
        )
        ax.legend(fontsize="small", loc="upper left")
    ax.set_xlabel("mode number")
    ax.set_ylabel(freq_label(unit))
    ax.set_xlim(0.3, f.size + 0.7)
    ax.set_ylim(0.0, 1.08 * float(f.max()) if f.size else 1.0)
    ax.set_title(f"{f.size} natural frequencies", fontsize="medium")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig
