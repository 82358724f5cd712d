"""The explorer's Bokeh figures and the data sources the page updates in place.

One frequency range is shared by the band diagram (vertical axis), the frequency response
(horizontal axis) and the pole chart (vertical axis): zooming one zooms the others.
Updating a view replaces the data of its :class:`~bokeh.models.ColumnDataSource`, never the
figure, so a redraw sends only numbers to the browser.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from bokeh import plotting as _plotting
from bokeh.core.properties import value
from bokeh.models import (
    BasicTicker,
    BasicTickFormatter,
    ColumnDataSource,
    DataRange1d,
    Range1d,
)
from bokeh.models.annotations import Span

from .compute import Views
from .motion import Animation, Deflection
from .steady import SteadyStates

# figure() takes the plot's properties as keyword arguments, which mypy 1.x cannot see in
# bokeh's annotations (it reports each as an unexpected argument); typed loosely on purpose.
figure: Any = _plotting.figure

__all__ = ["Figures", "unit_label"]

_BIG = 1e4  # dB: the shaded gaps span the whole response axis
_FLOOR = -400.0  # dB: deeper levels are drawn at the floor (exact values are in the data)


def unit_label(unit: str) -> str:
    """Axis label of a frequency unit.

    >>> unit_label("hz"), unit_label("Omega")
    ('f (Hz)', 'Ω = ω / ω0')
    """
    return "f (Hz)" if unit == "hz" else "Ω = ω / ω0"


def _sizes(count: int) -> Any:
    """Marker sizes: the cart large, the masses smaller the more of them are drawn."""
    size = np.full(count, 5.0 if count <= 101 else 2.5)
    size[0] = 10.0
    return size


def _empty(*keys: str) -> dict[str, list[float]]:
    return {k: [] for k in keys}


class Figures:
    """The band diagram, response, pole chart, deflected chain and animation figures."""

    def __init__(self, height: int = 300) -> None:
        self.freq = Range1d(start=0.0, end=3.5)
        tools = "pan,wheel_zoom,box_zoom,reset,save"
        self.gap_src = ColumnDataSource(_empty("lo", "hi"))
        self.band_src = ColumnDataSource(_empty("lo", "hi"))
        self.iso_src = ColumnDataSource(_empty("lo", "hi"))

        # band diagram: frequency (shared range) against the wavenumber per cell
        self.bands = figure(
            height=height,
            width=260,
            y_range=self.freq,
            x_range=Range1d(start=0.0, end=np.pi),
            tools=tools,
            title="Band diagram (equivalent lattice)",
            x_axis_label="β (rad per cell)",
        )
        self.branch_src = ColumnDataSource({"xs": [], "ys": []})
        self.bands.quad(
            left=0,
            right=np.pi,
            bottom="lo",
            top="hi",
            source=self.gap_src,
            fill_color="#f4a582",
            fill_alpha=0.5,
            line_alpha=0,
        )
        self.bands.quad(
            left=0,
            right=np.pi,
            bottom="lo",
            top="hi",
            source=self.band_src,
            fill_alpha=0,
            line_color="#555",
            line_dash="dashed",
        )
        self.bands.multi_line("xs", "ys", source=self.branch_src, line_width=2, color="#2166ac")

        # payload frequency response
        self.frf = figure(
            height=height,
            width=560,
            x_range=self.freq,
            tools="tap," + tools,
            title="Payload acceleration per cart acceleration (click to pick a frequency)",
            y_axis_label="dB (deeper than -400 drawn at -400)",
        )
        self.frf_src = ColumnDataSource(_empty("f", "db"))
        self.mode_src = ColumnDataSource(_empty("f", "y"))
        for src, color in ((self.gap_src, "#f4a582"), (self.iso_src, "#1b7837")):
            self.frf.quad(
                left="lo",
                right="hi",
                bottom=-_BIG,
                top=_BIG,
                source=src,
                fill_color=color,
                fill_alpha=0.25,
                line_alpha=0,
            )
        self.frf.quad(
            left="lo",
            right="hi",
            bottom=-_BIG,
            top=_BIG,
            source=self.band_src,
            fill_alpha=0,
            line_color="#555",
            line_dash="dashed",
        )
        line = self.frf.line("f", "db", source=self.frf_src, line_width=1.5, color="#2166ac")
        self.frf.scatter(
            "f",
            "y",
            source=self.mode_src,
            marker="inverted_triangle",
            size=7,
            color="#b2182b",
            legend_label="natural frequencies",
        )
        # the nonlinear steady states (harmonic balance): stable or not known solid,
        # unstable dashed; NaN breaks the line between runs
        self.nl_src = ColumnDataSource(_empty("f", "db"))
        self.nl_unstable_src = ColumnDataSource(_empty("f", "db"))
        self.nl_line = self.frf.line(
            "f", "db", source=self.nl_src, line_width=2, color="#e08214", legend_label="nonlinear"
        )
        self.nl_dashed = self.frf.line(
            "f",
            "db",
            source=self.nl_unstable_src,
            line_width=2,
            color="#e08214",
            line_dash="dashed",
            legend_label="nonlinear, unstable",
        )
        self.frf.legend.location = "bottom_left"
        self.frf.legend.background_fill_alpha = 0.6
        self.frf.y_range = DataRange1d(renderers=[line], range_padding=0.08)
        self._nl_items = [
            item
            for item in self.frf.legend[0].items
            if any(r in (self.nl_line, self.nl_dashed) for r in item.renderers)
        ]
        self.clear_steady()
        self.pick = Span(location=0.0, dimension="height", line_color="#762a83", line_width=2)
        self.frf.add_layout(self.pick)

        # poles in the s plane (upper half), frequency on the shared vertical range
        self.poles = figure(
            height=height + 30,
            width=260,
            y_range=self.freq,
            tools=tools,
            title="Poles",
            x_axis_label="Re s (same unit)",
        )
        self.pole_src = ColumnDataSource(_empty("re", "im"))
        self.eq_src = ColumnDataSource(_empty("re", "im"))
        self.poles.quad(
            left=-_BIG,
            right=_BIG,
            bottom="lo",
            top="hi",
            source=self.gap_src,
            fill_color="#f4a582",
            fill_alpha=0.4,
            line_alpha=0,
        )
        pr = self.poles.scatter(
            "re",
            "im",
            source=self.pole_src,
            marker="x",
            size=8,
            color="#2166ac",
            legend_label="poles",
        )
        self.poles.scatter(
            "re",
            "im",
            source=self.eq_src,
            marker="circle",
            size=6,
            fill_alpha=0,
            color="#b2182b",
            legend_label="equivalent",
        )
        # the legend below the plot: the poles fill the width (range_padding around their
        # real parts), so any corner inside covered some of them
        legend = self.poles.legend[0]
        legend.orientation = "horizontal"
        legend.location = "center"
        self.poles.add_layout(legend, "below")
        self.poles.x_range = DataRange1d(renderers=[pr], range_padding=0.3, min_interval=1e-3)

        # the deflected chain (steady state at the picked frequency) and the animation
        self.shape_src = ColumnDataSource(_empty("x", "y", "size"))
        self.shape = self._chain_figure("Steady state at the picked frequency", self.shape_src)
        self.shape.x_range = Range1d(start=-1.15, end=1.15)
        self.shape.xaxis.axis_label = "horizontal position / largest amplitude"
        self.frame_src = ColumnDataSource(_empty("x", "y", "size"))
        self.anim = self._chain_figure("Tone burst", self.frame_src)
        self.anim.xaxis.axis_label = "horizontal position (m)"
        self.anim.x_range = Range1d(start=-1.0, end=1.0)
        # three ticks, plain numbers: a 300 px axis of -3.000e-2 labels ran them together
        for chain_fig in (self.shape, self.anim):
            chain_fig.xaxis.ticker = BasicTicker(desired_num_ticks=3)
            chain_fig.xaxis.formatter = BasicTickFormatter(precision="auto", power_limit_low=-2)

    @staticmethod
    def _chain_figure(title: str, src: ColumnDataSource) -> Any:
        fig = figure(
            height=380,
            width=300,
            title=title,
            tools="pan,wheel_zoom,reset,save",
            y_axis_label="height below the cart (m)",
        )
        fig.line("x", "y", source=src, line_width=1.5, color="#444")
        fig.scatter("x", "y", source=src, size="size", color="#2166ac")
        return fig

    # ------------------------------------------------------------------ updates
    def set_unit(self, unit: str) -> None:
        label = unit_label(unit)
        self.bands.yaxis.axis_label = label
        self.frf.xaxis.axis_label = label
        self.poles.yaxis.axis_label = "Im s as " + label

    def update(self, views: Views) -> None:
        """Redraw the band diagram, the response and the pole chart for ``views``."""
        self.set_unit(views.unit)
        self.freq.start, self.freq.end = 0.0, views.view[1]
        gaps = np.array(views.gaps, dtype=float).reshape(-1, 2)
        self.gap_src.data = {"lo": gaps[:, 0], "hi": gaps[:, 1]}
        self.band_src.data = {"lo": [views.band[0]], "hi": [views.band[1]]}
        iso = views.isolation or []
        self.iso_src.data = {"lo": [b.low for b in iso], "hi": [b.high for b in iso]}
        if views.dispersion is not None:
            d = views.dispersion
            w = views.to_unit(d.omega)
            self.branch_src.data = {"xs": [d.beta] * w.shape[1], "ys": list(w.T)}
        else:
            self.branch_src.data = {"xs": [], "ys": []}
        with np.errstate(divide="ignore"):
            db = np.maximum(views.frf.db[:, 0], _FLOOR)
        self.frf_src.data = {"f": views.frf.frequencies, "db": db}
        nat = views.natural if views.natural is not None else np.zeros(0)
        top = float(np.nanmax(db)) if db.size else 0.0
        self.mode_src.data = {"f": nat, "y": np.full(nat.size, top)}
        if views.poles is not None:
            p = views.poles.poles
            p = p[p.imag >= 0]
            e = views.poles.equivalent
            e = e[e.imag >= 0]
            self.pole_src.data = {"re": views.to_unit(p.real), "im": views.to_unit(p.imag)}
            self.eq_src.data = {"re": views.to_unit(e.real), "im": views.to_unit(e.imag)}
        else:
            self.pole_src.data = _empty("re", "im")
            self.eq_src.data = _empty("re", "im")

    def set_steady(self, steady: SteadyStates) -> None:
        """Overlay the nonlinear steady states on the response, with their legend entry."""
        db = np.maximum(steady.db, _FLOOR)
        f = steady.frequencies
        if steady.stability_known:
            solid = np.where(steady.stable, db, np.nan)
            dashed = np.where(steady.stable, np.nan, db)
        else:
            solid, dashed = db, np.full(db.size, np.nan)
        self.nl_src.data = {"f": f, "db": solid}
        self.nl_unstable_src.data = {"f": f, "db": dashed}
        label = f"nonlinear, A = {steady.amplitude:.3g} m"
        solid_item, dashed_item = self._nl_items
        solid_item.label = value(label)
        solid_item.visible = True
        dashed_item.label = value(label + ", unstable")
        dashed_item.visible = bool(np.isfinite(dashed).any())

    def clear_steady(self) -> None:
        """Remove the nonlinear overlay and its legend entries."""
        self.nl_src.data = _empty("f", "db")
        self.nl_unstable_src.data = _empty("f", "db")
        for item in self._nl_items:
            item.visible = False

    def update_shape(self, shape: Deflection) -> None:
        self.pick.location = shape.frequency
        sizes = shape.sizes if shape.sizes is not None else _sizes(shape.x.size)
        self.shape_src.data = {"x": shape.x, "y": shape.y, "size": sizes}

    def set_animation(self, anim: Animation) -> None:
        from ..plotting.exaggeration import scale_label

        span = float(np.max(np.abs(anim.x))) or 1.0
        self.anim.x_range.start, self.anim.x_range.end = -1.1 * span, 1.1 * span
        self.anim.title.text = f"Tone burst ({scale_label(anim.scale)})"
        self.anim.xaxis.axis_label = (
            "horizontal position (m)"
            if anim.scale == 1
            else f"horizontal displacement x {anim.scale:g} (m)"
        )
        self.show_frame(anim, 0)

    def show_frame(self, anim: Animation, k: int) -> None:
        k = int(min(max(k, 0), anim.t.size - 1))
        sizes = anim.sizes if anim.sizes is not None else _sizes(anim.x.shape[1])
        self.frame_src.data = {"x": anim.x[k], "y": anim.y[k], "size": sizes}
