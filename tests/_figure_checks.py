"""Checks of figures from what they draw (shared by the figure tests): a legend's box against
the data's display points and patches, the images a report links, a GIF's frames."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np


def drawn(fig: Any) -> None:
    """Lay the figure out (the boxes below are in display pixels of the drawn figure)."""
    fig.canvas.draw()


def legend_box(ax: Any) -> Any:
    legend = ax.get_legend()
    assert legend is not None, "the axes have no legend"
    return legend.get_window_extent()


def points_inside(box: Any, ax: Any, line: Any) -> int:
    """How many of ``line``'s data points (within the axes' limits) fall in ``box``."""
    xy = np.column_stack([np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)])
    xy = xy[np.all(np.isfinite(xy), axis=1)]
    (x0, x1), (y0, y1) = sorted(ax.get_xlim()), sorted(ax.get_ylim())
    xy = xy[(xy[:, 0] >= x0) & (xy[:, 0] <= x1) & (xy[:, 1] >= y0) & (xy[:, 1] <= y1)]
    if xy.size == 0:
        return 0
    px = ax.transData.transform(xy)
    inside = (px[:, 0] > box.x0) & (px[:, 0] < box.x1) & (px[:, 1] > box.y0) & (px[:, 1] < box.y1)
    return int(inside.sum())


def boxes_overlap(a: Any, b: Any) -> bool:
    return bool(a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1)


def report_images(folder: Path) -> list[str]:
    """The image files report.md and report.html link, each checked to exist."""
    folder = Path(folder)
    md = (folder / "report.md").read_text()
    html = (folder / "report.html").read_text()
    links = re.findall(r"!\[[^\]]*\]\(([^)\s]+)\)", md) + re.findall(r"<img src='([^']+)'", html)
    missing = [name for name in links if not (folder / name).is_file()]
    assert not missing, f"the report links missing images: {missing}"
    return links


def gif_frames(path: Path) -> list[np.ndarray]:
    """The frames of a GIF as RGB arrays."""
    from PIL import Image

    frames = []
    with Image.open(path) as im:
        for k in range(im.n_frames):
            im.seek(k)
            frames.append(np.asarray(im.convert("RGB"), dtype=np.int16))
    return frames
