"""Plots of simulations: time histories, snapshots and animations."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ._common import axes, use_headless_backend

if TYPE_CHECKING:  # pragma: no cover
    from ..time.simulate import Simulation

__all__ = ["plot_simulation", "plot_snapshots", "animate"]


def plot_simulation(
    sim: Simulation, ax: Any = None, masses: Any = "payload", quantity: str = "angle"
) -> Any:
    """Time histories of the chosen masses."""
    from ..frequency.frf import parse_masses

    fig, ax = axes(ax, figsize=(6, 3.5))
    data = {"angle": sim.angles, "offset": sim.offsets, "position": sim.positions}[quantity]
    unit = {"angle": "rad", "offset": "m", "position": "m"}[quantity]
    for i in parse_masses(masses, data.shape[1]):
        ax.plot(sim.t, data[:, i - 1], lw=1, label=f"mass {i}")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"{quantity} ({unit})")
    ax.legend(fontsize="small")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def _shape(sim: Simulation, k: int, scale: float) -> tuple[np.ndarray, np.ndarray]:
    x0 = sim.cart_position[k]
    xs = np.concatenate(([x0], x0 + scale * (sim.positions[k] - x0)))
    ys = np.concatenate(([0.0], sim.heights[k]))
    return xs, ys


def plot_snapshots(sim: Simulation, times: ArrayLike, ax: Any = None, scale: float = 1.0) -> Any:
    """The chain's shape at several times (horizontal offsets multiplied by ``scale``)."""
    fig, ax = axes(ax, figsize=(5, 5))
    for tt in np.atleast_1d(np.asarray(times, dtype=float)):
        k = int(np.argmin(np.abs(sim.t - tt)))
        xs, ys = _shape(sim, k, scale)
        ax.plot(xs, ys, "o-", ms=3, lw=1, label=f"t = {sim.t[k]:.3g} s")
    ax.set_xlabel("horizontal position (m)" + (f", offsets x{scale:g}" if scale != 1 else ""))
    ax.set_ylabel("height (m)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize="small")
    fig.tight_layout()
    return fig


def animate(
    sim: Simulation,
    path: str,
    fps: int = 25,
    scale: float = 1.0,
    every: int | None = None,
    max_frames: int = 600,
) -> Any:
    """Write an animation of the chain (GIF through Pillow; MP4 needs ffmpeg), atomically.

    Every ``every``-th sample is a frame; by default the samples ``1/fps`` apart, so that the
    animation plays in real time (faster when that would take more than ``max_frames``).
    GIF frames are blitted: the axes are drawn once, then only the chain on each frame."""
    use_headless_backend()
    import matplotlib.pyplot as plt

    from ..core.atomic import atomic_path

    if every is None:
        dt = float(np.median(np.diff(sim.t))) if sim.t.size > 1 else 1.0
        every = max(round(1.0 / (fps * dt)), -(-sim.t.size // max_frames), 1)
    frames = range(0, sim.t.size, max(1, int(every)))
    fig, ax = plt.subplots(figsize=(4, 5))
    length = float(np.sum(sim.lengths))
    span = max(float(np.abs(sim.positions).max()) * scale, 0.2 * length)
    ax.set_xlim(-span * 1.2 + sim.cart_position.min(), span * 1.2 + sim.cart_position.max())
    ax.set_ylim(-1.1 * length, 0.1 * length)
    ax.set_aspect("equal")
    (line,) = ax.plot([], [], "o-", ms=4, lw=1.2, color="C0", animated=True)
    (cart,) = ax.plot([], [], "s", ms=10, color="k", animated=True)
    clock = ax.text(0.5, 1.02, "", transform=ax.transAxes, ha="center", animated=True)

    def draw(k: int) -> tuple[Any, ...]:
        xs, ys = _shape(sim, k, scale)
        line.set_data(xs, ys)
        cart.set_data([xs[0]], [0.0])
        clock.set_text(f"t = {sim.t[k]:.2f} s")
        return line, cart, clock

    try:
        with atomic_path(path) as tmp:
            if str(path).lower().endswith(".mp4"):
                _write_mp4(fig, draw, frames, fps, tmp)
            else:
                _write_gif(fig, draw, frames, fps, tmp)
    finally:
        plt.close(fig)
    return path


def _write_gif(fig: Any, draw: Any, frames: range, fps: int, tmp: Any) -> None:
    from PIL import Image

    canvas = fig.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    images = []
    for k in frames:
        canvas.restore_region(background)
        for artist in draw(k):
            fig.draw_artist(artist)
        rgb = np.asarray(canvas.buffer_rgba())[..., :3]
        images.append(Image.fromarray(rgb).quantize(colors=64))
    images[0].save(
        tmp,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=round(1000 / fps),
        loop=0,
    )


def _write_mp4(fig: Any, draw: Any, frames: range, fps: int, tmp: Any) -> None:
    from matplotlib.animation import FFMpegWriter, FuncAnimation

    for artist in draw(frames[0]):
        artist.set_animated(False)
    anim = FuncAnimation(fig, draw, frames=frames, blit=False)
    out = tmp.with_suffix(".mp4")
    anim.save(str(out), writer=FFMpegWriter(fps=fps))
    out.replace(tmp)
