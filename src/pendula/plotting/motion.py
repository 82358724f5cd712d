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

__all__ = [
    "plot_shaper",
    "plot_payload_sensitivity",
    "plot_moves",
    "animate_moves",
    "percent_text",
]


def plot_shaper(
    shaper: Shaper, ax: Any = None, chain: Chain | None = None, span: float = 0.6
) -> Any:
    """Residual vibration V (%) against frequency around the shaper's modes, with the
    chain's modes (dotted) and finite-chain gaps (shaded) marked; the impulses inset."""
    fig, a = axes(ax, figsize=(7, 4))
    w_hi = (1 + span) * float(shaper.modes.max()) if shaper.modes.size else 10.0
    w = np.linspace(1e-3, w_hi, 1500)
    a.plot(w, 100 * shaper.residual_vibration(w), label=f"{shaper.kind}")
    for i, wm in enumerate(shaper.modes):
        a.axvline(wm, color="k", lw=0.8, ls="--", label="design frequencies" if i == 0 else None)
    if chain is not None:
        from ..lattice.maps import finite_gaps

        shown = [w for w in chain.modes(k=min(chain.n, 50)).omega if w <= w_hi]
        for i, wm in enumerate(shown):
            a.axvline(wm, color="C3", lw=0.8, ls=":", label="chain modes" if i == 0 else None)
        for i, (lo, hi) in enumerate(finite_gaps(chain).edges):
            if lo < w_hi:
                a.axvspan(
                    lo, min(hi, w_hi), color="C2", alpha=0.15, label="gap" if i == 0 else None
                )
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


def percent_text(value: float) -> str:
    """A percentage as a legend prints it: three significant digits (100 reads "100", not
    ".2g"'s "1e+02").

    >>> percent_text(100.0), percent_text(0.01234), percent_text(3.0e-6)
    ('100 %', '0.0123 %', '3e-06 %')
    """
    return f"{value:.3g} %"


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
        lab = f"{name} ({res.durations[i]:.2f} s, {percent_text(res.percent()[i])} residual)"
        for a, y in zip(
            axs, (res.position, res.velocity, res.acceleration, res.sway), strict=False
        ):
            a.plot(res.t, y[i], lw=1, label=lab)
    for a, lab in zip(axs, ("x (m)", "v (m/s)", "a (m/s$^2$)", "payload offset (m)"), strict=False):
        a.set_ylabel(lab)
    axs[-1].set_xlabel("t (s)")
    axs[0].legend(fontsize="small", loc="lower right")
    if ax is None:
        fig.tight_layout()
    return fig


def animate_moves(
    sims: dict[str, Any],
    path: str,
    fps: int = 20,
    scale: float | str | None = "auto",
    max_frames: int = 400,
) -> Any:
    """A GIF of several simulations of one chain (``{name: Simulation}`` on one time
    grid), side by side: one panel per move, the chain hanging from its cart, the sway
    multiplied by ``scale`` (``"auto"``: a round factor making the largest sway of all the
    moves a tenth of the chain's length; 1 = true scale; the factor printed on the frame),
    the masses drawn with areas proportional to their masses. Written atomically; returns
    the path."""
    use_headless_backend()
    import matplotlib.pyplot as plt

    from ..core.atomic import atomic_path
    from .exaggeration import marker_areas, resolve_scale, scale_label
    from .time import _shape, _write_gif, motion_reference

    names = list(sims)
    first = sims[names[0]]
    dt = float(np.median(np.diff(first.t))) if first.t.size > 1 else 1.0
    every = max(round(1.0 / (fps * dt)), -(-first.t.size // max_frames), 1)
    frames = range(0, first.t.size, every)
    length = float(np.sum(first.lengths))
    about = motion_reference(first)[0]
    largest = max(
        motion_reference(s)[1] if motion_reference(s)[0] == about else 0.0 for s in sims.values()
    )
    factor = resolve_scale(scale, largest, length)
    drawn = np.array([[_shape(s, k, factor, about)[0] for k in frames] for s in sims.values()])
    lo = float(drawn.min()) - 0.1 * length
    hi = float(drawn.max()) + 0.1 * length
    fig, axs = plt.subplots(1, len(names), figsize=(3.2 * len(names), 4.8), sharey=True)
    axs = np.atleast_1d(axs)
    areas = marker_areas(first.point_masses)
    artists = []
    for a, name in zip(axs, names, strict=True):
        a.set_xlim(lo, hi)
        a.set_ylim(-1.1 * length, 0.1 * length)
        a.set_title(name, fontsize="small")
        a.set_xlabel("x (m)")
        (line,) = a.plot([], [], "-", lw=1.0, color="0.35", animated=True)
        bobs = a.scatter(
            np.zeros(areas.size), np.zeros(areas.size), s=areas, color="C0", zorder=3,
            animated=True,
        )  # fmt: skip
        (cart,) = a.plot([], [], "s", ms=9, color="k", animated=True)
        artists.append((line, bobs, cart))
    axs[0].set_ylabel("height (m)")
    what = "sway behind the cart" if about == "cart" else "displacements"
    fig.suptitle(
        scale_label(factor) if factor == 1 else f"{what} x {factor:g}",
        fontsize="medium",
        color="C3" if factor != 1 else "k",
    )
    clock = fig.text(0.01, 0.01, "", animated=True)
    fig.tight_layout()

    def draw(k: int) -> tuple[Any, ...]:
        out: list[Any] = []
        for (line, bobs, cart), sim in zip(artists, sims.values(), strict=True):
            xs, ys = _shape(sim, k, factor, about)
            line.set_data(xs, ys)
            bobs.set_offsets(np.column_stack((xs[1:], ys[1:])))
            cart.set_data([xs[0]], [0.0])
            out += [line, bobs, cart]
        clock.set_text(f"t = {first.t[k]:.2f} s")
        return (*out, clock)

    try:
        with atomic_path(path) as tmp:
            _write_gif(fig, draw, frames, fps, tmp)
    finally:
        plt.close(fig)
    return path
