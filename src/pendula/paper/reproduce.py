"""Regenerate every data-carrying figure panel of the paper and its Table 1, with a report."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from .. import ParameterError
from ..core.atomic import save_figure
from ..core.results import save_dataset
from ..report.writer import Panel, counts, headline, write_report
from .cases import CASE_I, CASE_II, CASE_III
from .experiment import ExperimentModel, MeasuredFRF
from .experiment_rigid import rigid_panel
from .figures import dispersion_panel, field_panel, frf_panel
from .figures_experiment import experiment_panel, pole_evolution_panel, table1_panel

__all__ = ["FIGURES", "reproduce", "NOTES", "QUICK", "FULL"]

#: Grid sizes of the full run and of ``--quick`` (which also writes no PDFs and saves the
#: PNGs at 100 dpi): FRF frequencies, fig5c frequencies, pulse-response length (periods of
#: omega0) behind the 2D FFTs, payload ratios of fig5b.
FULL = {"frf_points": 3000, "fig5c_points": 2500, "periods": 150, "rhos": 200, "dpi": 150}
QUICK = {"frf_points": 600, "fig5c_points": 600, "periods": 60, "rhos": 40, "dpi": 100}

FIGURES: dict[str, str] = {
    "fig2a": "case I FRF and poles, rho = 1e2",
    "fig2b": "case I FRF and poles, rho = 1e3",
    "fig2c": "case I dispersion contours (n = 31)",
    "fig3c": "case II FRF and poles",
    "fig3d": "case II steady states",
    "fig3e": "case II dispersion contours (n = 41)",
    "fig4c": "case III FRF and poles",
    "fig4d": "case III steady states",
    "fig4e": "case III dispersion contours (n = 41)",
    "fig5b": "experiment: pole evolution with rho",
    "fig5c": "experiment: transfer functions of the even masses",
    "table1": "Table 1: equivalent lattices",
    "fig5r": "experiment re-examined: rigid-body links and bobs (not in the paper)",
}

NOTES = [
    "All cases use m = l = 1, g = 9.81 (results in Omega do not depend on them).",
    "The equivalent system is the large-payload limit (K ~ g m_t diag(l), infinite payload "
    "in M^-1) forced like the actual chain, by e_1 x'' / l_1; its FRF equals the paper's "
    "closed forms (Eqs. 21, 27, 28, 33).",
    "The experiment's link length and masses are not given in the paper. With the ratios "
    "fixed, frequencies in Hz scale as sqrt(g / l) and do not depend on the masses. The "
    "default length (4.81 cm) puts sqrt(2) omega0 at 13.1 Hz; the paper's simulated range "
    "13.1-24.5 Hz then matches the large-payload bounds sqrt(2) .. sqrt(2/mu) omega0 (ratio "
    "1.86 vs the paper's 1.87). The exact finite chain at rho = 16.6 has a narrower gap "
    "(Omega 1.795-2.785); the measured 14.7-26.5 Hz is not derived from the model.",
    "The paper labels case III fixed-fixed; its lattice ends carry grounded springs and the "
    "chain keeps a zero-frequency mode. For even n a truncation mode lies in the gap at "
    "Omega^2 = 1 + 1/kappa.",
    "fig5r is not in the paper: the experiment's chain with links and bobs as rigid bodies "
    "(plates of stated mass and size, steel or brass bobs, the payload's rotary inertia), at "
    "the link length fitted in fig5c; every edge there is a prediction of the exact "
    "rigid-body model at assumed hardware values.",
]


def _build(
    name: str, quick: bool, model: ExperimentModel | None, measured: MeasuredFRF | None
) -> Panel:
    grid = QUICK if quick else FULL
    if name == "fig2a":
        return frf_panel(CASE_I, name, rho=1e2, points=grid["frf_points"])
    if name == "fig2b":
        return frf_panel(CASE_I, name, rho=1e3, points=grid["frf_points"])
    if name == "fig2c":
        return dispersion_panel(CASE_I, name, periods=grid["periods"])
    case = {"3": CASE_II, "4": CASE_III}.get(name[3])
    if case is not None:
        kind = name[4]
        if kind == "c":
            return frf_panel(case, name, points=grid["frf_points"])
        if kind == "d":
            return field_panel(case, name)
        return dispersion_panel(case, name, periods=grid["periods"])
    if name == "fig5b":
        return pole_evolution_panel(name, rhos=grid["rhos"])
    if name == "fig5c":
        return experiment_panel(name, model, measured, points=grid["fig5c_points"])
    if name == "fig5r":
        return rigid_panel(name, model)
    return table1_panel(name)


def reproduce(
    out: str | Path = "pendula-reproduction",
    only: list[str] | None = None,
    quick: bool = False,
    model: ExperimentModel | None = None,
    measured: MeasuredFRF | None = None,
    progress: Callable[[str, int, int], None] | None = None,
    pdf: bool | None = None,
) -> dict[str, Any]:
    """Regenerate the paper's figures into ``out``: PNG (and PDF) figures, a netCDF file of
    the data behind each, ``report.md`` and ``report.html``.

    Returns a summary dict: the ``rows``, ``agree`` of ``judged`` independent statements,
    ``fitted`` (agree by construction, not counted), ``differ`` (any row, fitted or not,
    outside its criterion), ``notes``, the ``headline`` and the seconds per figure.
    ``quick=True`` uses coarser grids and shorter simulations (see :data:`QUICK`)."""
    if only is not None and not only:
        raise ParameterError("only", f"None (every figure) or names from {', '.join(FIGURES)}", [])
    names = list(FIGURES) if only is None else only
    unknown = [n for n in names if n not in FIGURES]
    if unknown:
        raise ParameterError("--only", f"names from {', '.join(FIGURES)}", ",".join(unknown))
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    pdf = not quick if pdf is None else pdf
    dpi = (QUICK if quick else FULL)["dpi"]
    import matplotlib.pyplot as plt

    panels: list[Panel] = []
    timings: dict[str, float] = {}
    for k, name in enumerate(names):
        if progress:
            progress(name, k, len(names))
        t0 = time.perf_counter()
        panel = _build(name, quick, model, measured)
        if panel.figure is not None:
            fig = panel.figure
            save_figure(fig, out / f"{name}.png", dpi=dpi)
            if pdf:
                save_figure(fig, out / f"{name}.pdf")
            plt.close(fig)
        if panel.data is not None:
            save_dataset(panel.data, out / f"{name}.nc")
        panels.append(panel)
        timings[name] = time.perf_counter() - t0
    if progress:
        progress("report", len(names), len(names))
    header = "pendula: reproduction of Al Ba'ba'a, Callanan & Nouh (2019)"
    notes = list(NOTES)
    if quick:
        notes.insert(
            0,
            "Quick run (--quick): coarser grids and shorter simulations than the full run "
            f"({QUICK['frf_points']} instead of {FULL['frf_points']} FRF frequencies, "
            f"{QUICK['periods']} instead of {FULL['periods']} periods of omega0 behind the "
            f"2D FFTs, {QUICK['rhos']} instead of {FULL['rhos']} payload ratios in fig5b), "
            "PNG figures at 100 dpi and no PDFs. The criteria are the same.",
        )
    md, html = write_report(out, panels, header, notes)
    rows = [r for p in panels for r in p.rows]
    return {
        "out": str(out),
        "figures": [p.name for p in panels],
        "rows": [r.as_dict() for r in rows],
        **counts(rows),
        "headline": headline(rows),
        "report": [str(md), str(html)],
        "seconds": timings,
    }
