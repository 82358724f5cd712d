"""CLI command ``bands``: the cell, its equivalent lattice, the band gaps and the band diagram."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from ..core.atomic import save_figure
from ..report.format import clean, fmt_list
from ._options import FIGURE_SUFFIXES, check_outputs, out_console
from ._util import ForceOpt, handles_errors, load, print_json
from .app import ChainArg, command

__all__ = ["bands"]


def _gap_rows(pairs: Any, omega0: float) -> list[dict[str, float]]:
    return [
        {
            "low_rad_s": lo,
            "high_rad_s": hi,
            "low_hz": lo / (2 * np.pi),
            "high_hz": hi / (2 * np.pi),
            "low_Omega": lo / omega0,
            "high_Omega": hi / omega0,
        }
        for lo, hi in pairs
    ]


@command()
@handles_errors
def bands(
    chain_file: ChainArg,
    png: Annotated[
        Path | None,
        typer.Option(
            help="Band diagram to write (.png, .pdf, .svg); default bands.png, or none with --json."
        ),
    ] = None,
    unit: Annotated[
        str, typer.Option(help="Frequency unit of the diagram: Omega, hz or rad/s.")
    ] = "Omega",
    as_json: Annotated[
        bool, typer.Option("--json", help="Print JSON only (and write --png if given).")
    ] = False,
    force: ForceOpt = False,
) -> None:
    """The repeating cell, its equivalent lattice, its band gaps and the band diagram.

    Prints the cell's equivalent lattice (the paper's Table 1), the gaps of the large-payload
    lattice and of the finite chain in rad/s, Hz and Omega, and writes the band diagram.
    With --json nothing but the JSON is written unless --png is given.
    """
    from ..core.units import check_unit
    from ..lattice.bands import dispersion
    from ..lattice.maps import finite_gaps

    if png is None and not as_json:
        png = Path("bands.png")
    check_outputs([("--png", png, FIGURE_SUFFIXES)], inputs=[chain_file], force=force)
    unit = check_unit(unit)
    chain = load(chain_file)
    lat: Any
    if chain.is_rigid:  # rigid-body links: the string lattice with inerters
        from ..lattice.rigid import rigid_cell

        lat, disp = rigid_cell(chain), dispersion(chain)
    else:
        lat = chain.equivalent_lattice()
        disp = dispersion(lat)
    fg = finite_gaps(chain)
    if png is not None:
        fig = disp.plot(unit=unit)
        ax = fig.axes[0]
        scale = {"Omega": chain.omega0, "hz": 2 * np.pi, "rad/s": 1.0}[unit]
        for i, (lo, hi) in enumerate(fg.edges):
            label = f"finite chain (n = {chain.n}) gap edges" if i == 0 else None
            ax.axhline(lo / scale, color="C3", ls=":", lw=1, label=label)
            ax.axhline(hi / scale, color="C3", ls=":", lw=1)
        for i, w in enumerate(fg.truncation_modes):
            label = "truncation mode" if i == 0 else None
            ax.axhline(w / scale, color="C2", ls="-.", lw=1, label=label)
        ax.legend(fontsize="small", loc="lower right")
        save_figure(fig, png)
    summary = lat.summary()
    lattice_gaps = _gap_rows(disp.gaps, chain.omega0)
    chain_gaps = _gap_rows(fg.edges, chain.omega0)
    trunc = [float(x) for x in fg.truncation_modes]
    if as_json:
        kscale = max((abs(float(k)) for k in summary["cell_springs"]), default=1.0) or 1.0
        for key in ("cell_foundation", "boundary_springs"):
            summary[key] = clean(summary[key], kscale)
    if as_json:
        print_json(
            {
                "chain": chain.to_dict(),
                "omega0": chain.omega0,
                "lattice": summary,
                "lattice_gaps": lattice_gaps,
                "finite_chain_gaps": chain_gaps,
                "truncation_modes_rad_s": trunc,
                "png": None if png is None else str(png),
            }
        )
        return
    from rich.table import Table

    con = out_console()
    con.print(
        f"[bold]{chain.name or 'chain'}[/bold]: {chain.n} links, cell of {lat.period} "
        f"link(s), omega0 = {chain.omega0:.6g} rad/s"
    )
    con.print(
        f"equivalent lattice: {summary['classification']}, "
        f"boundaries {summary['boundary_conditions']}"
    )
    kscale = max((abs(float(k)) for k in summary["cell_springs"]), default=1.0) or 1.0
    con.print("  cell masses / m:           " + fmt_list(summary["cell_masses"]))
    con.print("  cell springs / m w0^2:     " + fmt_list(summary["cell_springs"]))
    con.print("  cell foundation / m w0^2:  " + fmt_list(summary["cell_foundation"], kscale))
    con.print("  boundary springs / m w0^2: " + fmt_list(summary["boundary_springs"], kscale))
    if "cell_inertances" in summary:
        con.print("  cell inerters / m:         " + fmt_list(summary["cell_inertances"]))
    if "string_cell_masses" in summary:
        con.print(
            "beaded-string picture (same frequencies): bead masses / m: "
            + fmt_list(summary["string_cell_masses"])
            + "; springs / m w0^2: "
            + fmt_list(summary["string_cell_springs"])
        )
    for title, rows in (
        ("large-payload lattice gaps", lattice_gaps),
        ("finite chain gaps", chain_gaps),
    ):
        table = Table(title=title)
        for col in ("rad/s", "Hz", "Omega"):
            table.add_column(col, justify="right")
        for r in rows:
            table.add_row(
                f"{r['low_rad_s']:.5g} - {r['high_rad_s']:.5g}",
                f"{r['low_hz']:.5g} - {r['high_hz']:.5g}",
                f"{r['low_Omega']:.5g} - {r['high_Omega']:.5g}",
            )
        con.print(table)
    if trunc:
        con.print(
            "truncation (in-gap) modes, Omega: "
            + ", ".join(f"{x / chain.omega0:.5g}" for x in trunc)
        )
    if png is not None:
        con.print(f"wrote {png}")
