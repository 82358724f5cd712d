"""Time histories of a simulation: the cart's excitation beside the masses' response, in
the same unit, drawn as a min/max band when there are more samples than pixels, and
optionally both amplitude spectra with the band gaps shaded."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ..core.errors import ParameterError
from ._common import MANY, line_colors, place_legend, use_headless_backend

if TYPE_CHECKING:  # pragma: no cover
    from ..time.simulation import Simulation

__all__ = ["plot_simulation", "SIM_OUTPUTS", "min_max_band", "amplitude_spectrum"]

#: What a time history shows (the frequency responses' vocabulary). ``displacement`` is the
#: absolute horizontal displacement from the start, m; ``acceleration`` the absolute
#: horizontal acceleration, m/s^2; both are shown with the cart's own beside.
SIM_OUTPUTS = ("displacement", "angle", "offset", "position", "acceleration")

#: The cart's counterpart of each output (None: the output has none, an angle or an offset
#: behind the cart).
_CART = {"displacement": True, "position": True, "acceleration": True}
_UNITS = {
    "displacement": "m",
    "angle": "rad",
    "offset": "m",
    "position": "m",
    "acceleration": "m/s$^2$",
}

#: Above this many samples a history is drawn as a band of the min and max of each of
#: :data:`BINS` consecutive slices (a line of 10^5 samples is a solid block at any width).
BINS = 800


def min_max_band(t: ArrayLike, y: ArrayLike, bins: int = BINS) -> tuple[np.ndarray, ...]:
    """``(t_mid, low, high)``: the signal's smallest and largest value in each of ``bins``
    consecutive slices (all samples kept: the band covers every extreme).

    >>> tm, lo, hi = min_max_band(np.arange(8.0), [0, 1, 0, -1, 0, 2, 0, -2], bins=2)
    >>> tm.tolist(), lo.tolist(), hi.tolist()
    ([1.5, 5.5], [-1.0, -2.0], [1.0, 2.0])
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    edges = np.linspace(0, t.size, bins + 1).round().astype(int)
    lo = np.minimum.reduceat(y, edges[:-1])
    hi = np.maximum.reduceat(y, edges[:-1])
    mid = 0.5 * (t[edges[:-1]] + t[edges[1:] - 1])
    return mid, lo, hi


def amplitude_spectrum(t: ArrayLike, y: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """``(f, |Y(f)|)``: frequencies (Hz) and the magnitude of the Fourier transform of the
    uniformly sampled ``y`` (``dt * |rfft|``, units of y times seconds).

    >>> f, a = amplitude_spectrum(np.arange(1000) * 1e-3, np.ones(1000))
    >>> float(f[np.argmax(a)]), round(float(a.max()), 6)
    (0.0, 1.0)
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    dt = float(t[1] - t[0])
    return np.fft.rfftfreq(t.size, dt), dt * np.abs(np.fft.rfft(y))


def _draw(ax: Any, t: np.ndarray, y: np.ndarray, color: Any, label: str) -> None:
    if t.size > 2 * BINS:
        tm, lo, hi = min_max_band(t, y)
        ax.fill_between(tm, lo, hi, color=color, lw=0.6, alpha=0.75, label=label)
    else:
        ax.plot(t, y, lw=1, color=color, label=label)


def _zoom_on_burst(ax: Any, t: np.ndarray, y: np.ndarray) -> Any:
    """An inset of the cart's motion over its active part (where it exceeds 1 % of its
    peak) when that is shorter than a tenth of the window (a burst: a spike at this scale).
    Returns the inset or None."""
    peak = float(np.max(np.abs(y)))
    active = np.flatnonzero(np.abs(y) > 0.01 * peak) if peak > 0 else np.zeros(0, int)
    if active.size == 0:
        return None
    t_hi = float(t[active[-1]])
    span = float(t[-1] - t[0])
    if t_hi - float(t[0]) >= 0.1 * span:
        return None
    end = min(float(t[0]) + 1.5 * (t_hi - float(t[0])), float(t[-1]))
    part = t <= end
    inset = ax.inset_axes((0.4, 0.12, 0.57, 0.76))
    inset.plot(t[part], y[part], color="k", lw=0.9)
    inset.set_xlim(float(t[0]), end)
    inset.set_title(f"the first {end - float(t[0]):.3g} s", fontsize="x-small", pad=2)
    inset.tick_params(labelsize="x-small")
    inset.grid(True, alpha=0.3)
    return inset


def _series(sim: Simulation, output: str) -> tuple[np.ndarray, np.ndarray | None]:
    """The masses' data (time first) and the cart's (None when there is no counterpart)."""
    if output == "displacement":
        return sim.positions - sim.positions[0], sim.cart_position - sim.cart_position[0]
    if output == "position":
        return sim.positions, sim.cart_position
    if output == "acceleration":
        return sim.accelerations, sim.cart_acceleration
    return (sim.angles if output == "angle" else sim.offsets), None


def plot_simulation(
    sim: Simulation,
    ax: Any = None,
    masses: Any = "payload",
    output: str = "displacement",
    quantity: str | None = None,
    spectra: bool = False,
    gaps_hz: Any = None,
    mark_hz: float | None = None,
) -> Any:
    """Time histories of ``output`` of ``masses`` ("payload", "all" or mass numbers, 1 =
    top), with the cart's in the same unit above them.

    ``output``: "displacement" (absolute horizontal, from the start, m), "position",
    "acceleration" (absolute, m/s^2), or "angle" / "offset" (no cart counterpart). More
    samples than :data:`BINS` are drawn as min/max bands. ``spectra=True`` adds the cart's
    and the masses' amplitude spectra (dB re the cart's peak) with ``gaps_hz`` ((low, high)
    Hz pairs) shaded and ``mark_hz`` (the excitation's frequency) marked. With ``ax`` given
    (one axes) the cart and the masses share it and no spectra are drawn. ``quantity`` is
    the former name of ``output``. Returns the figure.
    """
    from ..frequency.frf import parse_masses

    output = quantity if quantity is not None else output
    if output not in SIM_OUTPUTS:
        raise ParameterError("output", f"one of {', '.join(SIM_OUTPUTS)}", output)
    ids = parse_masses(masses, sim.angles.shape[1])
    data, cart = _series(sim, output)
    unit = _UNITS[output]
    colors = line_colors(ids.size)
    if ax is not None:
        fig = ax.figure
        ax_cart = ax_mass = ax
        ax_spec = None
    else:
        use_headless_backend()
        import matplotlib.pyplot as plt

        rows = 2 if cart is not None else 1
        wide = 7.5 if ids.size > MANY else 6.5
        if spectra:
            fig = plt.figure(figsize=(wide + 5.0, 2.3 * rows + 1.2))
            grid = fig.add_gridspec(rows, 2, width_ratios=(1.25, 1.0))
            ax_mass = fig.add_subplot(grid[rows - 1, 0])
            ax_cart = fig.add_subplot(grid[0, 0], sharex=ax_mass) if rows == 2 else ax_mass
            ax_spec = fig.add_subplot(grid[:, 1])
        else:
            fig, axs = plt.subplots(rows, 1, figsize=(wide, 2.3 * rows + 1.2), sharex=True)
            axs = np.atleast_1d(axs)
            ax_cart, ax_mass, ax_spec = axs[0], axs[-1], None
    t = sim.t
    if cart is not None:
        _draw(ax_cart, t, cart, "k", "cart")
        peak = float(np.max(np.abs(cart)))
        if ax_cart is not ax_mass:
            ax_cart.set_ylabel(f"cart\n{output} ({unit})")
            ax_cart.set_title(f"cart: the excitation (peak {peak:.3g} {unit})", fontsize="medium")
            ax_cart.grid(True, alpha=0.3)
            ax_cart.tick_params(labelbottom=False)
            _zoom_on_burst(ax_cart, t, cart)
    for color, i in zip(colors, ids, strict=True):
        _draw(ax_mass, t, data[:, i - 1], color, f"mass {i}")
    if ax_cart is not ax_mass:
        peak_m = float(np.max(np.abs(data[:, ids - 1])))
        title = f"response (peak {peak_m:.3g} {unit}"
        if cart is not None and peak > 0 and peak_m > 0:
            title += f", {20 * np.log10(peak_m / peak):+.0f} dB re the cart"
        ax_mass.set_title(title + ")", fontsize="medium")
    ax_mass.set_xlabel("time (s)")
    ax_mass.set_ylabel(f"{output} ({unit})")
    ax_mass.set_xlim(float(t[0]), float(t[-1]))
    place_legend(ax_mass, ids.size + (1 if ax_cart is ax_mass and cart is not None else 0))
    ax_mass.grid(True, alpha=0.3)
    if ax_spec is not None:
        _spectra(ax_spec, t, data[:, ids - 1], cart, ids, colors, gaps_hz, mark_hz, output)
    fig.tight_layout()
    return fig


def _spectra(
    ax: Any,
    t: np.ndarray,
    data: np.ndarray,
    cart: np.ndarray | None,
    ids: np.ndarray,
    colors: list[Any],
    gaps_hz: Any,
    mark_hz: float | None,
    output: str,
) -> None:
    """Amplitude spectra in dB re the largest of the cart's (else of the masses')."""
    from ._common import shade_gaps

    f, ref_amp = amplitude_spectrum(t, cart if cart is not None else data[:, 0])
    ref = float(ref_amp.max()) or 1.0
    top = 3.0 * mark_hz if mark_hz else float(f[np.argmax(ref_amp)]) * 3 or float(f[-1])
    keep = f <= min(top, float(f[-1]))
    lowest = 0.0
    with np.errstate(divide="ignore"):
        if cart is not None:
            db = 20 * np.log10(ref_amp[keep] / ref)
            ax.plot(f[keep], db, color="k", lw=1.0, label="cart")
        for j, (color, i) in enumerate(zip(colors, ids, strict=True)):
            db = 20 * np.log10(amplitude_spectrum(t, data[:, j])[1][keep] / ref)
            ax.plot(f[keep], db, color=color, lw=1.0, label=f"mass {i}")
            lowest = min(lowest, float(np.nanmin(np.where(np.isfinite(db), db, np.nan))))
    if gaps_hz:
        shade_gaps(
            ax, [g for g in gaps_hz if g[0] < top], color="#f4a582", label="band gap (chain)"
        )
    if mark_hz:
        ax.axvline(mark_hz, color="C3", lw=0.8, ls="--", label=f"excitation {mark_hz:.3g} Hz")
    ax.set_xlim(0.0, float(f[keep][-1]))
    ax.set_ylim(max(lowest - 5.0, -200.0), 30.0)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"amplitude spectrum of the {output}\n(dB re the cart's peak)")
    ax.set_title("spectra: what the chain lets through", fontsize="medium")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", loc="upper right", ncol=2)
