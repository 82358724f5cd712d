"""The files the page's download buttons give: the chain file, the figures and the data.

Each function returns the file's bytes; they are written through pendula's own writers
(:meth:`Chain.save`, the results' ``.save`` and ``.plot``) into a temporary folder.
"""

from __future__ import annotations

import io
import tempfile
import zipfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ..core.atomic import save_figure
from .compute import Views
from .motion import Deflection

__all__ = ["chain_file", "figures_zip", "data_zip", "frf_csv"]


def _via_file(name: str, write: Callable[[Path], object]) -> bytes:
    with tempfile.TemporaryDirectory(prefix="pendula-explore-") as tmp:
        path = Path(tmp) / name
        write(path)
        return path.read_bytes()


def chain_file(views: Views, suffix: str = ".toml") -> bytes:
    """The chain as a chain file (TOML or JSON), readable by :func:`pendula.load_chain`.

    >>> from pendula.explore import Settings, compute_views
    >>> from pendula import Chain, load_chain
    >>> text = chain_file(compute_views(Settings(n=4)))
    >>> b"payload = 1000.0" in text
    True
    """
    return _via_file(f"chain{suffix}", views.chain.save)


def frf_csv(views: Views) -> bytes:
    """The payload's frequency response as CSV."""
    return _via_file("frf.csv", views.frf.save)


def data_zip(views: Views, shape: Deflection | None = None) -> bytes:
    """A zip of netCDF files: the frequency response, the band diagram and the pole chart,
    and a CSV of the deflected chain shown."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("frf.nc", _via_file("frf.nc", views.frf.save))
        z.writestr("frf.csv", frf_csv(views))
        if views.dispersion is not None:
            z.writestr("bands.nc", _via_file("bands.nc", views.dispersion.save))
        if views.poles is not None:
            z.writestr("poles.nc", _via_file("poles.nc", views.poles.save))
        if shape is not None:
            pairs = zip(shape.x, shape.y, strict=True)
            rows = ["height_m,x_normalised"] + [f"{y!r},{x!r}" for x, y in pairs]
            z.writestr("deflection.csv", "\n".join(rows) + "\n")
        z.writestr("chain.toml", chain_file(views))
    return buf.getvalue()


def figures_zip(views: Views) -> bytes:
    """A zip of PNG figures (matplotlib, as the library draws them): the band diagram, the
    payload's frequency response and the pole chart."""
    import matplotlib.pyplot as plt

    figures = {"frf.png": views.frf.plot(unit=views.unit)}
    if views.dispersion is not None:
        figures["bands.png"] = views.dispersion.plot(unit=views.unit)
    if views.poles is not None:
        figures["poles.png"] = views.poles.plot()
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for name, fig in figures.items():

            def write(path: Path, fig: Any = fig) -> object:
                return save_figure(fig, path)

            z.writestr(name, _via_file(name, write))
            plt.close(fig)
    return buf.getvalue()
