"""Plots of simulations: time histories, snapshots and animations."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ..core.errors import ParameterError
from ._common import MANY, axes, line_colors, place_legend, use_headless_backend

if TYPE_CHECKING:  # pragma: no cover
    from ..time.simulate import Simulation

__all__ = ["plot_simulation", "plot_snapshots", "animate", "SIM_OUTPUTS"]

#: What a time history shows (the frequency responses' vocabulary; ``acceleration`` is the
#: absolute horizontal acceleration, m/s^2).
SIM_OUTPUTS = ("angle", "offset", "position", "acceleration")


def plot_simulation(
    sim: Simulation,
    ax: Any = None,
    masses: Any = "payload",
    output: str = "angle",
    quantity: str | None = None,
) -> Any:
    """Time histories of ``output`` ("angle", "offset", "position" or "acceleration") of
    ``masses`` ("payload", "all" or mass numbers, 1 = top). ``quantity`` is the former
    name of ``output``."""
    from ..frequency.frf import parse_masses

    output = quantity if quantity is not None else output
    if output not in SIM_OUTPUTS:
        raise ParameterError("output", f"one of {', '.join(SIM_OUTPUTS)}", output)
    ids = parse_masses(masses, sim.angles.shape[1])
    fig, ax = axes(ax, figsize=(7.5, 3.5) if ids.size > MANY else (6, 3.5))
    data = {
        "angle": lambda: sim.angles,
        "offset": lambda: sim.offsets,
        "position": lambda: sim.positions,
        "acceleration": lambda: sim.accelerations,
    }[output]()
    unit = {"angle": "rad", "offset": "m", "position": "m", "acceleration": "m/s$^2$"}[output]
    for color, i in zip(line_colors(ids.size), ids, strict=True):
        ax.plot(sim.t, data[:, i - 1], lw=1, label=f"mass {i}", color=color)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"{output} ({unit})")
    place_legend(ax, ids.size)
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
    length = float(np.sum(sim.lengths))
    x_all = sim.cart_position[:, None] + scale * (sim.positions - sim.cart_position[:, None])
    x_lo = min(float(x_all.min()), float(sim.cart_position.min()))
    x_hi = max(float(x_all.max()), float(sim.cart_position.max()))
    y_lo = min(float(sim.heights.min()), -length)
    margin = 0.05 * length
    # crop to the chain's reach, but keep the box at least a fifth as wide as it is tall
    width = max(x_hi - x_lo, 0.2 * (0.05 * length - y_lo))
    mid = 0.5 * (x_lo + x_hi)
    x0, x1 = mid - width / 2 - margin, mid + width / 2 + margin
    y0, y1 = y_lo - margin, margin
    ratio = (x1 - x0) / (y1 - y0)
    height_in = 5.0
    width_in = (height_in - 0.9) * ratio + 1.0  # the axes are about 0.9 in shorter
    fig, ax = plt.subplots(figsize=(min(max(width_in, 3.0), 12.0), height_in))
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("horizontal position (m)" + (f", offsets x{scale:g}" if scale != 1 else ""))
    ax.set_ylabel("height (m)")
    fig.tight_layout()
    (line,) = ax.plot([], [], "o-", ms=4, lw=1.2, color="C0", animated=True)
    (cart,) = ax.plot([], [], "s", ms=10, color="k", animated=True)
    clock = ax.text(0.02, 0.02, "", transform=ax.transAxes, ha="left", animated=True)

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
    # straight into the atomic temporary file: its name ends in .part, so name the container
    anim.save(str(tmp), writer=FFMpegWriter(fps=fps, extra_args=["-f", "mp4"]))
