"""Plots of command shapers and moves: sensitivity curves, trajectories, payload sway."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ._common import axes, use_headless_backend

if TYPE_CHECKING:  # pragma: no cover
    from ..model.chain import Chain
    from ..motion.chain_shapers import PayloadSensitivity
    from ..motion.move import MoveResult
    from ..motion.shapers import Shaper

__all__ = ["plot_shaper", "plot_payload_sensitivity", "plot_moves"]


def plot_shaper(
    shaper: Shaper, ax: Any = None, chain: Chain | None = None, span: float = 0.6
) -> Any:
    """Residual vibration V (%) against frequency around the shaper's modes, with the
    chain's modes (dotted) and finite-chain gaps (shaded) marked; the impulses inset."""
    fig, a = axes(ax, figsize=(7, 4))
    w_hi = (1 + span) * float(shaper.modes.max()) if shaper.modes.size else 10.0
    w = np.linspace(1e-3, w_hi, 1500)
    a.plot(w, 100 * shaper.residual_vibration(w), label=f"{shaper.kind}")
    for wm in shaper.modes:
        a.axvline(wm, color="k", lw=0.8, ls="--")
    if chain is not None:
        from ..lattice.maps import finite_gaps

        for wm in chain.modes(k=min(chain.n, 50)).omega:
            if wm <= w_hi:
                a.axvline(wm, color="C3", lw=0.8, ls=":")
        for lo, hi in finite_gaps(chain).edges:
            a.axvspan(lo, min(hi, w_hi), color="C2", alpha=0.15)
    a.set_xlabel(r"$\omega$ (rad/s)")
    a.set_ylabel("residual vibration V (%)")
    a.set_ylim(0, 105)
    inset = a.inset_axes([0.62, 0.55, 0.35, 0.4])
    inset.stem(shaper.times, shaper.amplitudes)
    inset.set_xlabel("t (s)", fontsize="small")
    inset.tick_params(labelsize="small")
    a.legend(loc="upper left", fontsize="small")
    return fig


def plot_payload_sensitivity(res: PayloadSensitivity, ax: Any = None) -> Any:
    """Residual payload sway (% of the unshaped move's) against payload mass."""
    fig, a = axes(ax, figsize=(6, 3.5))
    a.plot(res.payloads, 100 * res.ratio, marker=".")
    a.set_xlabel("payload (kg)")
    a.set_ylabel("residual sway (% of unshaped)")
    return fig


def plot_moves(res: MoveResult, ax: Any = None) -> Any:
    """Cart position, velocity, acceleration and payload sway of every move."""
    use_headless_backend()
    import matplotlib.pyplot as plt

    if ax is None:
        fig, axs = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    else:
        axs = np.atleast_1d(ax)
        fig = axs[0].figure
    for i, name in enumerate(res.names):
        lab = f"{name} ({res.durations[i]:.2f} s, {res.percent()[i]:.2g} %)"
        for a, y in zip(
            axs, (res.position, res.velocity, res.acceleration, res.sway), strict=False
        ):
            a.plot(res.t, y[i], lw=1, label=lab)
    for a, lab in zip(axs, ("x (m)", "v (m/s)", "a (m/s$^2$)", "payload offset (m)"), strict=False):
        a.set_ylabel(lab)
    axs[-1].set_xlabel("t (s)")
    axs[0].legend(fontsize="small", loc="lower right")
    return fig
