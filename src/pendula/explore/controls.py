"""The explorer page's controls, panes and layout (no behaviour: see :mod:`.app`).

:class:`Page` builds the widgets (one per control), the text panes and the figures, lays
them out, reads the controls into :class:`~pendula.explore.state.Settings` and serves the
download buttons' files. Stable CSS classes for tests and styling: ``pe-source``,
``pe-n``, ``pe-mu``, ``pe-kappa``, ``pe-rho``, ``pe-error`` (``pe-error-text``),
``pe-status`` (``pe-redraws`` with ``data-count``), ``pe-gap-edges``
(``pe-gap-edges-value``), ``pe-table``, ``pe-frf``, ``pe-poles``, ``pe-deflected``,
``pe-deflected-caption`` (``pe-deflected-text``), ``pe-pick``, ``pe-animation``,
``pe-animation-caption`` (``pe-animation-text``), ``pe-burst``, ``pe-player``,
``pe-save-chain``, ``pe-save-figures``, ``pe-save-data``, ``pe-save-csv``, and the
nonlinear steady states' ``pe-steady-amplitude``, ``pe-steady`` (the button) and
``pe-steady-caption`` (``pe-steady-text``).
"""

from __future__ import annotations

import html
import io
from typing import Any

import panel as pn

from ..core.errors import PendulaError
from ..model.chain import Chain
from .compute import Views
from .export import chain_file, data_zip, figures_zip, frf_csv
from .figures import Figures
from .motion import Animation, Deflection
from .state import Settings

__all__ = ["Page"]


#: The sidebar's width and its boxes' (px): a box and its margins (5 px a side) fit inside;
#: two boxes share a row. Panel's default box width (300 px) overflowed the 280 px sidebar.
SIDEBAR = 280
_BOX = 250
_HALF = 120


def _editable(name: str, start: float, end: float, value: Any, step: float, css: str) -> Any:
    return pn.widgets.EditableFloatSlider(
        label=name, start=start, end=end, value=value, step=step, css_classes=[css], width=_BOX
    )


class Page:
    """The widgets, panes, figures and layout of one explorer page.

    Parameters
    ----------
    chain : Chain, optional
        A chain to start from (as a loaded chain file).
    """

    def __init__(self, chain: Chain | None = None) -> None:
        s = Settings()
        w = pn.widgets
        self.source = w.RadioButtonGroup(
            label="chain",
            options={"ratios": "ratios", "cell pattern": "pattern", "chain file": "file"},
            value="file" if chain is not None else "ratios",
            css_classes=["pe-source"],
        )
        self.n = w.IntInput(label="n (links)", value=s.n, css_classes=["pe-n"], width=_BOX)
        self.mu = _editable("mu (mass ratio)", 0.05, 1.0, s.mu, 0.01, "pe-mu")
        self.kappa = _editable("kappa (length ratio)", 0.05, 1.0, s.kappa, 0.01, "pe-kappa")
        self.rho = _editable("log10 rho (payload ratio)", -1.0, 6.0, s.log10_rho, 0.1, "pe-rho")
        self.mass = w.FloatInput(
            label="mass of link 1 (kg)", value=s.mass, css_classes=["pe-mass"], width=_BOX
        )
        self.length = w.FloatInput(
            label="length of link 1 (m)", value=s.length, css_classes=["pe-length"], width=_BOX
        )
        self.cell_masses = w.TextInput(
            label="cell masses (x mass)", value=s.cell_masses, width=_BOX
        )
        self.cell_lengths = w.TextInput(
            label="cell lengths (x length)", value=s.cell_lengths, width=_BOX
        )
        self.file = w.FileInput(accept=".toml,.json", css_classes=["pe-file"], width=_BOX)
        self.joints = w.FloatInput(label="joint dampers (N m s/rad)", value=s.joints, width=_BOX)
        self.drag = w.FloatInput(label="air drag per mass (N s/m)", value=s.drag, width=_BOX)
        self.zeta = w.FloatInput(label="modal damping ratio", value=s.zeta, width=_BOX)
        self.unit = w.RadioButtonGroup(
            label="unit",
            options={"Omega": "Omega", "Hz": "hz"},
            value=s.unit,
            css_classes=["pe-unit"],
        )
        self.band_lo = w.FloatInput(label="band of interest: low", value=s.band[0], width=_HALF)
        self.band_hi = w.FloatInput(label="high", value=s.band[1], width=_HALF)
        self.threshold = w.FloatInput(
            label="isolation threshold (dB)", value=s.threshold_db, width=_BOX
        )
        self.pick_input = w.FloatInput(label="picked frequency", value=2.0, css_classes=["pe-pick"])
        self.cycles = w.IntInput(label="burst cycles", value=5, width=120)
        self.amplitude = w.FloatInput(label="burst amplitude (m)", value=0.01, width=120)
        self.nonlinear = w.Checkbox(label="nonlinear", value=False)
        self.burst = w.Button(
            label="Simulate tone burst", color="primary", css_classes=["pe-burst"]
        )
        self.steady_amplitude = w.FloatInput(
            label="cart amplitude A (m)",
            value=0.001,
            start=0.0,
            width=150,
            css_classes=["pe-steady-amplitude"],
        )
        self.steady = w.Button(
            label="Steady states (harmonic balance)", css_classes=["pe-steady"], width=250
        )
        self.steady_caption = pn.pane.HTML(
            "", css_classes=["pe-steady-caption"], width=560, height=40
        )
        self.player = w.Player(
            label="frame",
            start=0,
            end=1,
            value=0,
            interval=40,
            loop_policy="loop",
            width=300,
            css_classes=["pe-player"],
            disabled=True,
        )
        self.downloads = [
            w.FileDownload(
                callback=self._chain_bytes,
                filename="chain.toml",
                label="Save chain file",
                css_classes=["pe-save-chain"],
            ),
            w.FileDownload(
                callback=self._figure_bytes,
                filename="pendula-figures.zip",
                label="Save figures (PNG)",
                css_classes=["pe-save-figures"],
            ),
            w.FileDownload(
                callback=self._data_bytes,
                filename="pendula-data.zip",
                label="Save data (netCDF)",
                css_classes=["pe-save-data"],
            ),
            w.FileDownload(
                callback=self._csv_bytes,
                filename="frf.csv",
                label="Save response (CSV)",
                css_classes=["pe-save-csv"],
            ),
        ]
        self.error = pn.pane.HTML("", visible=False, css_classes=["pe-error"])
        # fixed sizes: the page does not jump when a text changes
        self.status = pn.pane.HTML("", css_classes=["pe-status"], width=900, height=22)
        self.edges = pn.pane.HTML("", css_classes=["pe-gap-edges"], width=900, height=22)
        self.table = pn.pane.HTML("", css_classes=["pe-table"], width=560)
        self.shape_caption = pn.pane.HTML(
            "", css_classes=["pe-deflected-caption"], width=300, height=40
        )
        self.anim_caption = pn.pane.HTML(
            "", css_classes=["pe-animation-caption"], width=300, height=58
        )
        self._caption("press Simulate for a tone burst at the picked frequency")
        self.fig = Figures()
        self.file_chain = chain
        self.views: Views | None = None
        self.shape: Deflection | None = None
        self.animation: Animation | None = None
        self.main = self._layout()
        self.source.param.watch(self._source_shown, "value")
        self._source_shown()

    # ------------------------------------------------------------------ layout
    def _layout(self) -> Any:
        f = self.fig
        sidebar = pn.Column(
            "### Chain",
            self.source,
            self.n,
            self.mu,
            self.kappa,
            self.rho,
            self.mass,
            self.length,
            self.cell_masses,
            self.cell_lengths,
            "chain file (.toml, .json)",
            self.file,
            "### Damping",
            self.joints,
            self.drag,
            self.zeta,
            "### Band of interest",
            self.unit,
            pn.Row(self.band_lo, self.band_hi),
            self.threshold,
            "### Save",
            *self.downloads,
            width=SIDEBAR,
        )
        plots = pn.Row(
            pn.pane.Bokeh(f.bands),
            pn.Column(
                pn.pane.Bokeh(f.frf),
                pn.Row(self.steady_amplitude, self.steady),
                self.steady_caption,
                css_classes=["pe-frf"],
            ),
            pn.Column(pn.pane.Bokeh(f.poles), css_classes=["pe-poles"]),
        )
        shapes = pn.Row(
            pn.Column(
                pn.pane.Bokeh(f.shape),
                self.shape_caption,
                self.pick_input,
                css_classes=["pe-deflected"],
            ),
            pn.Column(
                pn.pane.Bokeh(f.anim),
                self.anim_caption,
                pn.Row(self.cycles, self.amplitude),
                self.nonlinear,
                self.burst,
                self.player,
                css_classes=["pe-animation"],
            ),
            self.table,
        )
        self.results = pn.Column(self.edges, plots, shapes)
        main = pn.Column("## pendula explorer", self.error, self.status, self.results)
        return pn.Row(sidebar, main)

    def servable(self) -> Any:
        """The page's root layout."""
        return self.main

    # ------------------------------------------------------------------ settings
    def settings(self) -> Settings:
        """The controls' values."""
        return Settings(
            source=self.source.value,
            n=self.n.value,
            mu=self.mu.value,
            kappa=self.kappa.value,
            log10_rho=self.rho.value,
            mass=self.mass.value,
            length=self.length.value,
            cell_masses=self.cell_masses.value,
            cell_lengths=self.cell_lengths.value,
            file_chain=self.file_chain,
            joints=self.joints.value,
            drag=self.drag.value,
            zeta=self.zeta.value,
            unit=self.unit.value,
            band=(self.band_lo.value, self.band_hi.value),
            threshold_db=self.threshold.value,
        )

    def _source_shown(self, *events: Any) -> None:
        """Show the controls of the chosen chain source only."""
        src = self.source.value
        for box in (self.mu, self.kappa):
            box.visible = src == "ratios"
        for box in (self.cell_masses, self.cell_lengths):
            box.visible = src == "pattern"
        for box in (self.n, self.rho, self.mass, self.length):
            box.visible = src != "file"

    def _steady_caption(self, text: str) -> None:
        self.steady_caption.object = f'<span class="pe-steady-text">{html.escape(text)}</span>'

    def _caption(self, text: str) -> None:
        self.anim_caption.object = f'<span class="pe-animation-text">{html.escape(text)}</span>'

    # ------------------------------------------------------------------ downloads
    def _need_views(self) -> Views:
        if self.views is None:
            raise PendulaError("nothing computed yet")
        return self.views

    def _chain_bytes(self) -> Any:
        return io.BytesIO(chain_file(self._need_views()))

    def _figure_bytes(self) -> Any:
        return io.BytesIO(figures_zip(self._need_views()))

    def _data_bytes(self) -> Any:
        return io.BytesIO(data_zip(self._need_views(), self.shape))

    def _csv_bytes(self) -> Any:
        return io.BytesIO(frf_csv(self._need_views()))
