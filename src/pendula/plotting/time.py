"""Plots of simulations: time histories, snapshots and animations."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ._common import axes, use_headless_backend
from .history import SIM_OUTPUTS, plot_simulation

if TYPE_CHECKING:  # pragma: no cover
    from ..time.simulate import Simulation

__all__ = [
    "plot_simulation",
    "plot_snapshots",
    "animate",
    "animation_scale",
    "motion_reference",
    "SIM_OUTPUTS",
]


def _shape(
    sim: Simulation, k: int, scale: float, about: str = "cart"
) -> tuple[np.ndarray, np.ndarray]:
    """The cart's and the masses' drawn horizontal positions and heights at sample ``k``.

    ``about="cart"`` multiplies the masses' offsets behind the cart by ``scale`` (the cart
    at its true place: a move of metres); ``about="rest"`` multiplies every displacement
    from the hanging chain under the cart's first position, the cart's own included (a
    millimetre burst)."""
    x_cart = float(sim.cart_position[k])
    if about == "rest":
        ref = float(sim.cart_position[0])
        xs = ref + scale * (np.concatenate(([x_cart], sim.positions[k])) - ref)
    else:
        xs = np.concatenate(([x_cart], x_cart + scale * (sim.positions[k] - x_cart)))
    ys = np.concatenate(([0.0], sim.heights[k]))
    return xs, ys


def motion_reference(sim: Simulation) -> tuple[str, float]:
    """What an animation exaggerates and the largest such displacement, m.

    A cart travelling less than :data:`~pendula.plotting.exaggeration.VISIBLE_FRACTION` of
    the chain's length (a burst, a harmonic) is exaggerated with the chain, about the hanging
    chain (``"rest"``); a longer travel (a move) is drawn true and only the sway behind the
    cart exaggerated (``"cart"``)."""
    from .exaggeration import VISIBLE_FRACTION

    length = float(np.sum(sim.lengths))
    c0 = float(sim.cart_position[0])
    travel = float(np.max(np.abs(sim.cart_position - c0)))
    if travel < VISIBLE_FRACTION * length:
        largest = max(travel, float(np.max(np.abs(sim.positions - c0))))
        return "rest", largest
    return "cart", float(np.max(np.abs(sim.offsets)))


def animation_scale(sim: Simulation, scale: float | str | None = "auto") -> float:
    """The factor :func:`animate` draws ``sim`` with: ``scale`` itself, or for ``"auto"``
    the round factor making its largest displacement a tenth of the chain's length."""
    from .exaggeration import resolve_scale

    _, largest = motion_reference(sim)
    return resolve_scale(scale, largest, float(np.sum(sim.lengths)))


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
    scale: float | str | None = "auto",
    every: int | None = None,
    max_frames: int = 600,
    t_max: float | None = None,
) -> Any:
    """Write an animation of the chain (GIF through Pillow; MP4 needs ffmpeg), atomically.

    Every ``every``-th sample up to ``t_max`` (default: the end) is a frame; by default the
    samples ``1/fps`` apart, so that the animation plays in real time (faster when that would
    take more than ``max_frames``). A playback slower or faster than real time is printed
    beside the clock (``1/17 speed``).
    ``scale`` multiplies the displacements (see :func:`motion_reference`); ``"auto"`` picks a
    round factor making the largest a tenth of the chain's length, 1 is true scale. The
    factor is printed on every frame; the masses are drawn with areas proportional to their
    masses. GIF frames are blitted: the axes are drawn once, then only the chain on each
    frame."""
    use_headless_backend()
    import matplotlib.pyplot as plt

    from ..core.atomic import atomic_path
    from .exaggeration import marker_areas, scale_label

    length = float(np.sum(sim.lengths))
    about, _ = motion_reference(sim)
    factor = animation_scale(sim, scale)
    last = sim.t.size if t_max is None else int(np.searchsorted(sim.t, t_max, side="right"))
    last = max(last, 1)
    if every is None:
        dt = float(np.median(np.diff(sim.t))) if sim.t.size > 1 else 1.0
        every = max(round(1.0 / (fps * dt)), -(-last // max_frames), 1)
    frames = range(0, last, max(1, int(every)))[:max_frames]
    speed = _speed_text(sim, frames, fps)
    drawn = np.array([_shape(sim, k, factor, about)[0] for k in frames])
    x_lo, x_hi = float(drawn.min()), float(drawn.max())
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
    fig, ax = plt.subplots(figsize=(min(max(width_in, 4.0), 12.0), height_in))
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    what = "displacement" if about == "rest" else "offset behind the cart"
    ax.set_xlabel("horizontal position (m)" + ("" if factor == 1 else f"\n{what} x {factor:g}"))
    ax.set_ylabel("height (m)")
    ax.set_title(scale_label(factor), fontsize="medium", color="C3" if factor != 1 else "k")
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 0.95))
    areas = marker_areas(sim.point_masses)
    (line,) = ax.plot([], [], "-", lw=1.0, color="0.35", animated=True)
    bobs = ax.scatter(
        np.zeros(areas.size), np.zeros(areas.size), s=areas, color="C0", zorder=3, animated=True
    )
    (cart,) = ax.plot([], [], "s", ms=10, color="k", animated=True)
    # the clock in the figure's top right corner, outside the axes: inside, it covered the
    # payload of a narrow chain
    clock = fig.text(0.99, 0.995, "", fontsize="small", ha="right", va="top", animated=True)

    def draw(k: int) -> tuple[Any, ...]:
        xs, ys = _shape(sim, k, factor, about)
        line.set_data(xs, ys)
        bobs.set_offsets(np.column_stack((xs[1:], ys[1:])))
        cart.set_data([xs[0]], [0.0])
        clock.set_text(f"t = {sim.t[k]:.3g} s{speed}")
        return line, bobs, cart, clock

    try:
        with atomic_path(path) as tmp:
            if str(path).lower().endswith(".mp4"):
                _write_mp4(fig, draw, frames, fps, tmp)
            else:
                _write_gif(fig, draw, frames, fps, tmp)
    finally:
        plt.close(fig)
    return path


def _speed_text(sim: Simulation, frames: range, fps: int) -> str:
    """``""`` for real-time playback (within 10 %), else a second line of the clock,
    ``"1/17 speed"`` or ``"x 3 speed"``."""
    if len(frames) < 2:
        return ""
    rate = float(sim.t[frames[1]] - sim.t[frames[0]]) * fps  # simulated s per played s
    if 0.9 <= rate <= 1.1:
        return ""
    return f"\n1/{1 / rate:.2g} speed" if rate < 1 else f"\nx {rate:.2g} speed"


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
