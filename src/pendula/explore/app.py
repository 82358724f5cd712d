"""The explorer's page: Panel controls wired to the views.

:class:`Explorer` builds one page (one per browser session). Every control change reads
the controls into :class:`~pendula.explore.state.Settings`, computes
:class:`~pendula.explore.compute.Views` and updates the figures in place. Chains of up to
:data:`LIVE_LINKS` links are redrawn in the callback; longer ones in a worker thread while
the page shows a loading indicator (the latest setting wins). A bad value shows the
library's message in the page's error box (``pe-error``) and leaves the views as they were.

Stable CSS classes for tests and styling: ``pe-mu``, ``pe-n``, ``pe-error``,
``pe-gap-edges``, ``pe-status``, ``pe-table``, ``pe-frf``, ``pe-deflected``,
``pe-deflected-caption``, ``pe-animation``, ``pe-animation-caption``, ``pe-save-chain``.
"""

from __future__ import annotations

import asyncio
import html
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import panel as pn
from bokeh.events import Tap

from ..core.errors import PendulaError
from ..model.chain import Chain
from ..model.io import load_chain
from .compute import Views, compute_views
from .export import chain_file, data_zip, figures_zip, frf_csv
from .figures import Figures
from .motion import Animation, Deflection, burst_animation, deflection
from .state import Settings
from .tables import gap_edges_html, summary_html

__all__ = ["Explorer", "LIVE_LINKS"]

#: Longest chain redrawn inside the callback; longer ones are computed in a thread.
LIVE_LINKS = 2000


def _editable(name: str, start: float, end: float, value: Any, step: float, css: str) -> Any:
    return pn.widgets.EditableFloatSlider(
        label=name, start=start, end=end, value=value, step=step, css_classes=[css], width=250
    )


class Explorer:
    """One explorer page.

    Parameters
    ----------
    chain : Chain, optional
        A chain to start from (as a loaded chain file); otherwise the paper's case II.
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
        self.n = w.IntInput(label="n (links)", value=s.n, css_classes=["pe-n"], width=250)
        self.mu = _editable("mu (mass ratio)", 0.05, 1.0, s.mu, 0.01, "pe-mu")
        self.kappa = _editable("kappa (length ratio)", 0.05, 1.0, s.kappa, 0.01, "pe-kappa")
        self.rho = _editable("log10 rho (payload ratio)", -1.0, 6.0, s.log10_rho, 0.1, "pe-rho")
        self.mass = w.FloatInput(label="mass of link 1 (kg)", value=s.mass, css_classes=["pe-mass"])
        self.length = w.FloatInput(
            label="length of link 1 (m)", value=s.length, css_classes=["pe-length"]
        )
        self.cell_masses = w.TextInput(label="cell masses (x mass)", value=s.cell_masses)
        self.cell_lengths = w.TextInput(label="cell lengths (x length)", value=s.cell_lengths)
        self.file = w.FileInput(accept=".toml,.json", css_classes=["pe-file"])
        self.joints = w.FloatInput(label="joint dampers (N m s/rad)", value=s.joints)
        self.drag = w.FloatInput(label="air drag per mass (N s/m)", value=s.drag)
        self.zeta = w.FloatInput(label="modal damping ratio", value=s.zeta)
        self.unit = w.RadioButtonGroup(
            label="unit",
            options={"Omega": "Omega", "Hz": "hz"},
            value=s.unit,
            css_classes=["pe-unit"],
        )
        self.band_lo = w.FloatInput(label="band of interest: low", value=s.band[0], width=120)
        self.band_hi = w.FloatInput(label="high", value=s.band[1], width=120)
        self.threshold = w.FloatInput(label="isolation threshold (dB)", value=s.threshold_db)
        self.pick_input = w.FloatInput(label="picked frequency", value=2.0, css_classes=["pe-pick"])
        self.cycles = w.IntInput(label="burst cycles", value=5, width=120)
        self.amplitude = w.FloatInput(label="burst amplitude (m)", value=0.01, width=120)
        self.nonlinear = w.Checkbox(label="nonlinear", value=False)
        self.burst = w.Button(
            label="Simulate tone burst", color="primary", css_classes=["pe-burst"]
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
            "", css_classes=["pe-animation-caption"], width=300, height=40
        )
        self._caption("press Simulate for a tone burst at the picked frequency")
        self.fig = Figures()
        self.fig.frf.on_event(Tap, self._tapped)
        self.file_chain = chain
        self.views: Views | None = None
        self.shape: Deflection | None = None
        self.animation: Animation | None = None
        self.redraws = 0
        self._busy = False
        self._quiet = False
        self._pending: Settings | None = None
        self.main = self._layout()
        controls = [
            self.source,
            self.n,
            self.mu,
            self.kappa,
            self.rho,
            self.mass,
            self.length,
            self.cell_masses,
            self.cell_lengths,
            self.joints,
            self.drag,
            self.zeta,
            self.band_lo,
            self.band_hi,
            self.threshold,
        ]
        for c in controls:
            c.param.watch(self._changed, "value")
        self.source.param.watch(self._source_shown, "value")
        self._source_shown()
        self.unit.param.watch(self._unit_changed, "value")
        self.file.param.watch(self._file_loaded, "value")
        self.pick_input.param.watch(self._picked, "value")
        self.burst.on_click(self._simulate)
        self.player.param.watch(self._frame, "value")
        self._changed()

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
            width=280,
        )
        plots = pn.Row(
            pn.pane.Bokeh(f.bands),
            pn.Column(pn.pane.Bokeh(f.frf), css_classes=["pe-frf"]),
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

    def _show_error(self, exc: BaseException | str | None) -> None:
        if exc is None:
            self.error.visible = False
            self.error.object = ""
        else:
            self.error.object = (
                '<div class="pe-error-text" style="color: #a00; background: #fdecea; '
                'border: 1px solid #e0a0a0; padding: 6px 10px; border-radius: 4px">'
                f"{html.escape(f'Not redrawn: {exc}')}</div>"
            )
            self.error.visible = True

    # ------------------------------------------------------------------ redraws
    def _changed(self, *events: Any) -> None:
        if self._quiet:
            return
        try:
            s = self.settings()
            n = s.chain().n  # cheap; checks the chain before any analysis
        except (PendulaError, TypeError, ValueError) as exc:
            self._show_error(exc)
            return
        if n <= LIVE_LINKS:
            self._redraw(s)
        elif self._busy:
            self._pending = s
        else:
            self._busy = True
            self.results.loading = True
            self.status.object = f'<span class="pe-status-text">computing {n} links...</span>'

            async def run() -> None:
                await self._redraw_async(s)

            pn.state.execute(run)

    async def _redraw_async(self, s: Settings) -> None:
        loop = asyncio.get_running_loop()
        while True:
            try:
                views: Views | BaseException = await loop.run_in_executor(None, compute_views, s)
            except (PendulaError, TypeError, ValueError) as exc:
                views = exc
            if self._pending is None:
                break
            s, self._pending = self._pending, None
        self._busy = False
        with pn.io.unlocked():  # after an await: outside Bokeh's document lock
            self.results.loading = False
            if isinstance(views, BaseException):
                self._show_error(views)
            else:
                self._apply(views)

    def _redraw(self, s: Settings) -> None:
        try:
            views = compute_views(s)
        except (PendulaError, TypeError, ValueError) as exc:
            self._show_error(exc)
            return
        self._apply(views)

    def _apply(self, views: Views) -> None:
        t0 = time.perf_counter()
        with pn.io.hold():  # one message to the browser for the whole redraw
            self._apply_views(views, t0)

    def _apply_views(self, views: Views, t0: float) -> None:
        self._show_error(None)
        self.views = views
        self.fig.update(views)
        pick = self.pick_input.value
        if not (pick and views.view[0] <= pick <= views.view[1]):
            pick = float(np.mean(views.gaps[-1])) if views.gaps else float(np.mean(views.band))
        self._set_pick(pick)
        self.edges.object = gap_edges_html(views)
        self.table.object = summary_html(views)
        self.redraws += 1
        ms = 1e3 * (views.seconds + time.perf_counter() - t0)
        self.status.object = (
            f'<span class="pe-status-text"><span class="pe-redraws" data-count="{self.redraws}">'
            f"redraw {self.redraws}</span>: {views.chain.n} links, computed in {ms:.0f} ms on "
            "the server</span>"
        )

    # ------------------------------------------------------------------ picking
    def _tapped(self, event: Any) -> None:
        if event.x is not None and event.x > 0:
            self.pick_input.value = round(float(event.x), 6)

    def _picked(self, event: Any) -> None:
        if self.views is not None and not self._quiet and event.new is not None:
            self._set_pick(event.new)

    def _set_pick(self, frequency: float) -> None:
        v = self.views
        if v is None:
            return
        try:
            shape = deflection(v.chain, frequency, v.unit, v.damping)
        except (PendulaError, TypeError, ValueError) as exc:
            self._show_error(exc)
            return
        self.shape = shape
        if self.pick_input.value != frequency:
            self.pick_input.value = frequency
        self.fig.update_shape(shape)
        unit = "Hz" if v.unit == "hz" else "Omega"
        self.shape_caption.object = (
            f'<span class="pe-deflected-text">steady state at {unit} = <b>{frequency:.4f}</b>: '
            f"payload / cart {shape.payload_db:.1f} dB</span>"
        )

    # ------------------------------------------------------------------ other controls
    def _unit_changed(self, event: Any) -> None:
        """Keep the band of interest and the pick on the same physical frequencies."""
        v = self.views
        if v is not None:
            f = 2 * np.pi / v.omega0 if event.new == "Omega" else v.omega0 / (2 * np.pi)
            self._quiet = True
            try:
                for box in (self.band_lo, self.band_hi, self.pick_input):
                    if box.value is not None:
                        box.value = round(box.value * f, 6)
            finally:
                self._quiet = False
        self._changed()

    def _source_shown(self, *events: Any) -> None:
        """Show the controls of the chosen chain source only."""
        src = self.source.value
        for box in (self.mu, self.kappa):
            box.visible = src == "ratios"
        for box in (self.cell_masses, self.cell_lengths):
            box.visible = src == "pattern"
        for box in (self.n, self.rho, self.mass, self.length):
            box.visible = src != "file"

    def _file_loaded(self, event: Any) -> None:
        if not event.new:
            return
        name = Path(self.file.filename or "chain.toml").name
        suffix = ".json" if name.lower().endswith(".json") else ".toml"
        with tempfile.TemporaryDirectory(prefix="pendula-explore-") as tmp:
            path = Path(tmp) / f"uploaded{suffix}"
            path.write_bytes(event.new)
            try:
                self.file_chain = load_chain(path)
            except PendulaError as exc:
                self._show_error(str(exc).replace(str(path), name))
                return
        if self.source.value != "file":
            self.source.value = "file"  # redraws
        else:
            self._changed()

    def _simulate(self, event: Any) -> None:
        v = self.views
        if v is None or self.pick_input.value is None:
            return
        self._caption("simulating...")
        self.burst.loading = True
        args = (
            v.chain,
            float(self.pick_input.value),
            v.unit,
            v.damping,
            self.cycles.value,
            self.amplitude.value,
            self.nonlinear.value,
        )

        async def run() -> None:
            await self._simulate_async(args)

        pn.state.execute(run)

    async def _simulate_async(self, args: tuple[Any, ...]) -> None:
        loop = asyncio.get_running_loop()
        try:
            anim = await loop.run_in_executor(None, lambda: burst_animation(*args))
        except (PendulaError, TypeError, ValueError) as exc:
            with pn.io.unlocked():
                self.burst.loading = False
                self._caption(f"not simulated: {exc}")
            return
        with pn.io.unlocked():
            self._show_animation(anim)

    def _show_animation(self, anim: Animation) -> None:
        self.burst.loading = False
        self.animation = anim
        self.fig.set_animation(anim)
        kind = "nonlinear" if anim.nonlinear else "linear"
        self._caption(
            f"{kind} run, burst at {anim.frequency_hz:.4g} Hz, {anim.t.size} frames over "
            f"{anim.t[-1]:.3g} s; largest payload swing {np.max(np.abs(anim.payload)):.3g} m"
        )
        self.player.disabled = False
        self.player.end = anim.t.size - 1
        self.player.value = 0

    def _caption(self, text: str) -> None:
        self.anim_caption.object = f'<span class="pe-animation-text">{html.escape(text)}</span>'

    def _frame(self, event: Any) -> None:
        if self.animation is not None:
            self.fig.show_frame(self.animation, event.new)

    # ------------------------------------------------------------------ downloads
    def _need_views(self) -> Views:
        if self.views is None:
            raise PendulaError("nothing computed yet")
        return self.views

    def _chain_bytes(self) -> Any:
        import io

        return io.BytesIO(chain_file(self._need_views()))

    def _figure_bytes(self) -> Any:
        import io

        return io.BytesIO(figures_zip(self._need_views()))

    def _data_bytes(self) -> Any:
        import io

        return io.BytesIO(data_zip(self._need_views(), self.shape))

    def _csv_bytes(self) -> Any:
        import io

        return io.BytesIO(frf_csv(self._need_views()))
