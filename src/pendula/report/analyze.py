"""``pendula analyze``: the paper's kind of report for any chain (a recipe on the public
API: modes, gaps, equivalent lattice, FRF to the payload, isolation bands, dispersion)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..core.atomic import save_figure
from ..core.results import save_dataset
from ..model.chain import Chain
from .format import db_level, format_summary
from .writer import Panel, write_report

__all__ = ["analyze"]


def analyze(
    chain: Chain,
    out: str | Path = "pendula-analysis",
    threshold_db: float = -20.0,
    output: str = "acceleration",
    masses: Any = "payload",
    input: str = "displacement",  # noqa: A002 - the API's name
) -> dict[str, Any]:
    """Analyse ``chain`` and write figures, data and ``report.md``/``report.html`` to
    ``out``.

    The frequency response is of ``output`` at ``masses`` per unit cart ``input`` (as in
    :func:`pendula.frequency_response`); the isolation bands are where the last of those
    masses stays below ``threshold_db``. Returns a summary (``lines`` of text and the
    numbers, in rad/s)."""
    from ..lattice.maps import finite_gaps
    from ..plotting._common import use_headless_backend

    use_headless_backend()
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    panels: list[Panel] = []
    lines = [
        f"{chain!r}",
        f"omega0 = {chain.omega0:.6g} rad/s ({chain.omega0 / (2 * np.pi):.6g} Hz)",
    ]
    modes = chain.modes(k=min(chain.n, 2000))
    panels.append(
        Panel(
            "modes",
            f"natural frequencies ({len(modes)} lowest)",
            None,  # drawn below, with the gaps
            modes.to_xarray(),
            text="\n".join(
                f"mode {i + 1}: {w:.6g} rad/s, {h:.6g} Hz, Omega {o:.5g}"
                for i, w, h, o in zip(
                    modes.index[:30], modes.omega[:30], modes.hz[:30], modes.Omega[:30], strict=True
                )
            ),
        )
    )
    lines.append(f"lowest mode {modes.hz[0]:.4g} Hz; highest computed {modes.hz[-1]:.4g} Hz")
    top = float(modes.omega[-1]) * 1.2
    gaps_rad: list[tuple[float, float]] = []
    from ..lattice.bands import MAX_CELL

    lat: Any = None
    if chain.payload > 0 and chain.is_rigid:  # the string lattice with inerters
        from ..lattice.rigid import rigid_cell, rigid_period

        lat = rigid_cell(chain) if rigid_period(chain) <= MAX_CELL else None
        if lat is None:
            lines.append("no repeating cell: the chain has no Bloch band gaps to report")
    elif chain.payload > 0:
        lat = chain.equivalent_lattice()
    if lat is not None and lat.period > MAX_CELL:
        lines.append("no repeating cell: the chain has no Bloch band gaps to report")
    elif lat is not None:
        s = lat.summary()
        gaps = chain.band_gaps()
        gaps_rad = list(gaps)
        fg = finite_gaps(chain)
        lines.append(
            f"equivalent lattice: {s['classification']} (cell of {s['period']} "
            f"links, boundaries {s['boundary_conditions']})"
        )
        for (lo, hi), (a, b) in zip(gaps.hz, fg.edges, strict=True):
            lines.append(
                f"lattice gap {lo:.4g} - {hi:.4g} Hz; finite chain gap "
                f"{a / (2 * np.pi):.4g} - {b / (2 * np.pi):.4g} Hz"
            )
        if fg.truncation_modes.size:
            lines.append(
                "in-gap (truncation) modes: "
                + ", ".join(f"{w / (2 * np.pi):.4g} Hz" for w in fg.truncation_modes)
            )
        from ..lattice.bands import dispersion

        disp = dispersion(chain if chain.is_rigid else lat)
        fig = disp.plot(unit="hz")
        panels.append(
            Panel(
                "bands",
                "band diagram of the large-payload lattice",
                fig,
                disp.to_xarray(),
                text=format_summary(s)
                + "\n"
                + "\n".join(
                    f"lattice gap {i + 1}: {lo:.4g} - {hi:.4g} Hz"
                    for i, (lo, hi) in enumerate(gaps.hz)
                ),
            )
        )
    panels[0].figure = modes.plot(unit="hz", kind="stem", gaps=gaps_rad)
    freqs = np.linspace(top / 2000, top, 2000)
    frf = chain.frequency_response(freqs, output=output, masses=masses, input=input)
    fig = frf.plot(unit="hz")
    bands = frf.isolation_bands(threshold_db)
    text = ", ".join(
        f"{b.low / (2 * np.pi):.4g}-{b.high / (2 * np.pi):.4g} Hz ({b.kind})" for b in bands
    )
    who = "payload" if frf.masses[-1] == chain.n else f"mass {frf.masses[-1]}"
    level = db_level(threshold_db, frf.response_unit)
    lines.append(f"{who} isolated below {level} in: {text or 'nowhere'}")
    panels.append(
        Panel(
            "frf",
            f"{frf.description}, mass{'es' * (frf.masses.size > 1)} "
            + ", ".join(map(str, frf.masses)),
            fig,
            frf.to_xarray(),
            text=f"{who} isolated below {level}: {text or 'nowhere'}",
        )
    )
    for p in panels:
        if p.figure is not None:
            f = p.figure
            save_figure(f, out / f"{p.name}.png")
            plt.close(f)
        if p.data is not None:
            save_dataset(p.data, out / f"{p.name}.nc")
    write_report(
        out,
        panels,
        f"pendula analysis: {chain.name or 'chain'}",
        lines,
        notes_title="Summary",
        notes_first=True,
    )
    return {
        "lines": lines,
        "isolation_bands_rad_s": [(b.low, b.high) for b in bands],
        "gaps_rad_s": gaps_rad,
    }
