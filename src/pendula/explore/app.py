"""The explorer's page: the controls of :mod:`.controls` wired to the views.

:class:`Explorer` is one page (one per browser session). Every control change reads
the controls into :class:`~pendula.explore.state.Settings`, computes
:class:`~pendula.explore.compute.Views` and updates the figures in place. Chains of up to
:data:`LIVE_LINKS` links are redrawn in the callback; longer ones in a worker thread while
the page shows a loading indicator (the latest setting wins). A bad value shows the
library's message in the page's error box (``pe-error``) and leaves the views as they were.
The steady-states button balances the nonlinear chain over the band of interest
(:mod:`.steady`) in a worker thread and overlays the payload's level on the response
until the chain or another view setting changes.

The page's stable CSS classes are listed in :mod:`pendula.explore.controls`.
"""

from __future__ import annotations

import asyncio
import html
import tempfile
import time
from collections.abc import Callable, Coroutine
from pathlib import Path
from typing import Any

import numpy as np
import panel as pn
from bokeh.events import Tap

from ..core.errors import ChainFileError, PendulaError
from ..model.chain import Chain
from ..model.io import chain_from_dict, read_table
from ..plotting.exaggeration import scale_label
from .compute import Views, cached_views
from .controls import Page
from .motion import Animation, burst_animation, deflection
from .state import MAX_LINKS, MAX_UPLOAD_BYTES, Settings, check_size, declared_links
from .steady import HARMONICS, SteadyStates, cached_steady_states, check_steady
from .tables import gap_edges_html, summary_html

__all__ = ["Explorer", "LIVE_LINKS"]

#: Longest chain redrawn inside the callback; longer ones are computed in a thread.
LIVE_LINKS = 2000
#: The error box's prefix for the steady states' errors.
STEADY_ERROR = "No steady states"


class Explorer(Page):
    """One explorer page.

    Parameters
    ----------
    chain : Chain, optional
        A chain to start from (as a loaded chain file); otherwise the paper's case II.
    scale : float or "auto"
        The tone-burst animation's exaggeration (1 = true scale).
    """

    def __init__(self, chain: Chain | None = None, scale: float | str = "auto") -> None:
        super().__init__(chain)
        self.scale = scale
        self.fig.frf.on_event(Tap, self._tapped)
        self.redraws = 0
        self._busy = False
        self._quiet = False
        self._error_what: str | None = None
        self._pending: Settings | None = None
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
        self.unit.param.watch(self._unit_changed, "value")
        self.file.param.watch(self._file_loaded, "value")
        self.pick_input.param.watch(self._picked, "value")
        self.burst.on_click(self._simulate)
        self.steady.on_click(self._steady_pressed)
        self.view_settings: Settings | None = None
        self.steady_states: SteadyStates | None = None
        self._steady_views: Views | None = None
        self.player.param.watch(self._frame, "value")
        self.cached = False
        # computed when the page is shown (at once outside a server), not when it is served
        pn.state.onload(self._changed)

    def _show_error(self, exc: BaseException | str | None, what: str = "Not redrawn") -> None:
        self._error_what = None if exc is None else what
        if exc is None:
            self.error.visible = False
            self.error.object = ""
        else:
            self.error.object = (
                '<div class="pe-error-text" style="color: #a00; background: #fdecea; '
                'border: 1px solid #e0a0a0; padding: 6px 10px; border-radius: 4px">'
                f"{html.escape(f'{what}: {exc}')}</div>"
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
                views: Views | BaseException = await loop.run_in_executor(None, self._views, s)
            except (PendulaError, TypeError, ValueError) as exc:
                views = exc
            done = s
            if self._pending is None:
                break
            s, self._pending = self._pending, None
        self._busy = False
        with pn.io.unlocked():  # after an await: outside Bokeh's document lock
            self.results.loading = False
            if isinstance(views, BaseException):
                self._show_error(views)
            else:
                self._apply(views, done)

    def _views(self, s: Settings) -> Views:
        views, self.cached = cached_views(s)
        return views

    def _redraw(self, s: Settings) -> None:
        try:
            views = self._views(s)
        except (PendulaError, TypeError, ValueError) as exc:
            self._show_error(exc)
            return
        self._apply(views, s)

    def _apply(self, views: Views, settings: Settings) -> None:
        t0 = time.perf_counter()
        with pn.io.hold():  # one message to the browser for the whole redraw
            self._apply_views(views, settings, t0)

    def _apply_views(self, views: Views, settings: Settings, t0: float) -> None:
        self._show_error(None)
        self.views = views
        self.view_settings = settings
        self.fig.update(views)
        self._steady_offer(views, settings)
        pick = self.pick_input.value
        if not (pick and views.view[0] <= pick <= views.view[1]):
            pick = float(np.mean(views.gaps[-1])) if views.gaps else float(np.mean(views.band))
        self._set_pick(pick)
        self.edges.object = gap_edges_html(views)
        self.table.object = summary_html(views)
        self.redraws += 1
        ms = 1e3 * ((0.0 if self.cached else views.seconds) + time.perf_counter() - t0)
        how = " (views from the server's cache)" if self.cached else ""
        self.status.object = (
            f'<span class="pe-status-text"><span class="pe-redraws" data-count="{self.redraws}">'
            f"redraw {self.redraws}</span>: {views.chain.n} links, computed in {ms:.0f} ms on "
            f"the server{how}</span>"
        )

    # ------------------------------------------------------------------ steady states
    def _steady_offer(self, views: Views, settings: Settings) -> None:
        """After a redraw: drop an overlay of other views and say what the button does
        (or, disabled, why not)."""
        if views is self._steady_views:
            return
        self.steady_states, self._steady_views = None, None
        self.fig.clear_steady()
        try:
            check_steady(settings)
        except PendulaError as exc:
            self.steady.disabled = True
            self._steady_caption(f"no steady states here: {exc}")
            return
        self.steady.disabled = False
        self._steady_caption(
            f"nonlinear steady states over the band of interest at cart amplitude A "
            f"({HARMONICS} harmonics, joint dampers and drag)"
        )

    def _steady_pressed(self, event: Any = None) -> None:
        job = self._steady_job()
        if job is not None:
            pn.state.execute(job)

    def _steady_job(self) -> Callable[[], Coroutine[Any, Any, None]] | None:
        """The press's work for the server's event loop (None when there is nothing to do)."""
        v, s = self.views, self.view_settings
        if v is None or s is None or self.steady.loading:
            return None
        amplitude = self.steady_amplitude.value
        self.steady.loading = True
        self._steady_caption("balancing...")

        async def run() -> None:
            await self._steady_async(s, amplitude, v)

        return run

    async def _steady_async(self, s: Settings, amplitude: float | None, v: Views) -> None:
        loop = asyncio.get_running_loop()
        try:
            result, cached = await loop.run_in_executor(None, cached_steady_states, s, amplitude)
        except (PendulaError, TypeError, ValueError) as exc:
            with pn.io.unlocked():
                self.steady.loading = False
                if v is self.views:  # not when the views changed meanwhile
                    self._show_error(exc, STEADY_ERROR)
                    self._steady_caption(f"not computed: {exc}")
            return
        with pn.io.unlocked():
            self.steady.loading = False
            if v is self.views:  # not when the views changed meanwhile
                self._show_steady(result, v, cached)

    def _show_steady(self, steady: SteadyStates, views: Views, cached: bool = False) -> None:
        if self._error_what == STEADY_ERROR:  # another control's message stays
            self._show_error(None)
        self.steady_states, self._steady_views = steady, views
        self.fig.set_steady(steady)
        unit = "Hz" if steady.unit == "hz" else "Omega"
        folds = (
            "folds at " + ", ".join(f"{f:.4g}" for f in steady.folds)
            if steady.folds.size
            else "no folds"
        )
        how = "from the server's cache" if cached else f"in {steady.seconds:.1f} s"
        stab = "" if steady.stability_known else "; stability not computed"
        self._steady_caption(
            f"nonlinear, A = {steady.amplitude:.3g} m: worst {steady.worst_db:.1f} dB at "
            f"{unit} = {steady.worst_frequency:.4f} in the band of interest (linear "
            f"{views.band_worst_db:.1f} dB); {folds}{stab}; {steady.frequencies.size} "
            f"points, {steady.harmonics} harmonics, {how}"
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

    def _file_loaded(self, event: Any) -> None:
        if not event.new:
            return
        name = Path(self.file.filename or "chain.toml").name
        if len(event.new) > MAX_UPLOAD_BYTES:
            self._show_error(
                f"{name}: too large for the explorer ({len(event.new)} bytes, over "
                f"{MAX_UPLOAD_BYTES}; it shows chains of up to {MAX_LINKS} links)"
            )
            return
        suffix = ".json" if name.lower().endswith(".json") else ".toml"
        with tempfile.TemporaryDirectory(prefix="pendula-explore-") as tmp:
            path = Path(tmp) / f"uploaded{suffix}"
            path.write_bytes(event.new)
            try:
                data = read_table(path, "chain file", ChainFileError)
                n = declared_links(data)
                if n is not None:
                    check_size(n, "chain file")  # before the chain's arrays are built
                self.file_chain = chain_from_dict(data, source=str(path))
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
        args: dict[str, Any] = {
            "chain": v.chain,
            "frequency": float(self.pick_input.value),
            "unit": v.unit,
            "damping": v.damping,
            "cycles": self.cycles.value,
            "amplitude": self.amplitude.value,
            "nonlinear": self.nonlinear.value,
            "scale": self.scale,
        }

        async def run() -> None:
            await self._simulate_async(args)

        pn.state.execute(run)

    async def _simulate_async(self, args: dict[str, Any]) -> None:
        loop = asyncio.get_running_loop()
        try:
            anim = await loop.run_in_executor(None, lambda: burst_animation(**args))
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
            f"{anim.t[-1]:.3g} s; largest payload swing {np.max(np.abs(anim.payload)):.3g} m; "
            f"{scale_label(anim.scale)}"
        )
        self.player.disabled = False
        self.player.end = anim.t.size - 1
        self.player.value = 0

    def _frame(self, event: Any) -> None:
        if self.animation is not None:
            self.fig.show_frame(self.animation, event.new)
