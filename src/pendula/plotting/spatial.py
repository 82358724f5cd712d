"""Plots of 3D (spherical-chain) simulations: paths from above, offsets over time, 3D paths
and a 3D animation."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..core.errors import ParameterError
from ._common import axes, line_colors, place_legend, use_headless_backend

if TYPE_CHECKING:  # pragma: no cover
    from ..time.spherical_result import SphericalSimulation

__all__ = ["plot_spherical", "animate_spherical", "VIEWS"]

VIEWS = ("top", "time", "3d")


def plot_spherical(
    sim: SphericalSimulation, ax: Any = None, masses: Any = "payload", view: str = "top"
) -> Any:
    """The bobs' paths from above (``"top"``), their x and y offsets from the cart over time
    (``"time"``) or their 3D paths (``"3d"``), for ``masses`` ("payload", "all" or numbers,
    1 = top)."""
    from ..frequency.frf import parse_masses

    if view not in VIEWS:
        raise ParameterError("view", f"one of {', '.join(VIEWS)}", view)
    ids = parse_masses(masses, sim.lengths.size)
    p = sim.positions
    colors = line_colors(ids.size)
    if view == "3d":
        use_headless_backend()
        import matplotlib.pyplot as plt

        if ax is None:
            fig = plt.figure(figsize=(5.5, 5))
            ax = fig.add_subplot(projection="3d")
        fig = ax.figure
        for color, i in zip(colors, ids, strict=True):
            ax.plot(p[:, i - 1, 0], p[:, i - 1, 1], p[:, i - 1, 2], lw=1, color=color,
                    label=f"mass {i}")  # fmt: skip
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_zlabel("z (m)")
        place_legend(ax, ids.size)
        return fig
    fig, ax = axes(ax, figsize=(5.5, 4.5) if view == "top" else (6.5, 3.5))
    if view == "top":
        for color, i in zip(colors, ids, strict=True):
            ax.plot(p[:, i - 1, 0], p[:, i - 1, 1], lw=1, color=color, label=f"mass {i}")
        ax.plot(sim.cart_position[:, 0], sim.cart_position[:, 1], "k--", lw=0.8, label="cart")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_aspect("equal", adjustable="datalim")
    else:
        for color, i in zip(colors, ids, strict=True):
            for axis, style in ((0, "-"), (1, "--")):
                off = p[:, i - 1, axis] - sim.cart_position[:, axis]
                ax.plot(sim.t, off, style, lw=1, color=color,
                        label=f"mass {i}, {'xy'[axis]}")  # fmt: skip
        ax.set_xlabel("time (s)")
        ax.set_ylabel("offset from the cart (m)")
    place_legend(ax, ids.size)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def animate_spherical(
    sim: SphericalSimulation,
    path: str,
    fps: int = 25,
    every: int | None = None,
    max_frames: int = 300,
) -> Any:
    """Write a 3D animation of the chain (GIF through Pillow; MP4 needs ffmpeg), atomically.

    Every ``every``-th sample is a frame (default: real time, or faster to stay within
    ``max_frames``). The box is fixed: the whole motion's reach, equal scales."""
    use_headless_backend()
    import matplotlib.pyplot as plt

    from ..core.atomic import atomic_path

    if every is None:
        dt = float(np.median(np.diff(sim.t))) if sim.t.size > 1 else 1.0
        every = max(round(1.0 / (fps * dt)), -(-sim.t.size // max_frames), 1)
    frames = range(0, sim.t.size, max(1, int(every)))
    pts = sim.joint_positions
    lo, hi = pts.min(axis=(0, 1)), pts.max(axis=(0, 1))
    mid = 0.5 * (lo + hi)
    half = 0.55 * max(float(np.max(hi - lo)), 1e-9)
    fig = plt.figure(figsize=(5.5, 5.5))
    ax = fig.add_subplot(projection="3d")
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    (line,) = ax.plot([], [], [], "o-", ms=3, lw=1.2, color="C0")
    (cart,) = ax.plot([], [], [], "s", ms=8, color="k")
    (trace,) = ax.plot([], [], [], lw=0.6, color="C1", alpha=0.6)
    clock = ax.text2D(0.02, 0.02, "", transform=ax.transAxes)

    def draw(k: int) -> None:
        q = pts[k]
        line.set_data_3d(q[:, 0], q[:, 1], q[:, 2])
        cart.set_data_3d([q[0, 0]], [q[0, 1]], [q[0, 2]])
        tail = pts[: k + 1, -1]
        trace.set_data_3d(tail[:, 0], tail[:, 1], tail[:, 2])
        clock.set_text(f"t = {sim.t[k]:.2f} s")

    try:
        with atomic_path(path) as tmp:
            if str(path).lower().endswith(".mp4"):
                from matplotlib.animation import FFMpegWriter, FuncAnimation

                anim = FuncAnimation(fig, draw, frames=frames, blit=False)
                anim.save(str(tmp), writer=FFMpegWriter(fps=fps, extra_args=["-f", "mp4"]))
            else:
                _write_gif(fig, draw, frames, fps, tmp)
    finally:
        plt.close(fig)
    return path


def _write_gif(fig: Any, draw: Any, frames: range, fps: int, tmp: Any) -> None:
    from PIL import Image

    images = []
    for k in frames:
        draw(k)
        fig.canvas.draw()  # 3D axes cannot be blitted: the projection redraws the scene
        rgb = np.asarray(fig.canvas.buffer_rgba())[..., :3]
        images.append(Image.fromarray(rgb).quantize(colors=64))
    images[0].save(
        tmp,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=round(1000 / fps),
        loop=0,
    )
