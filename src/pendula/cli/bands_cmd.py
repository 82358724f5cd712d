"""CLI command ``bands``: the cell, its equivalent lattice, the band gaps and the band diagram."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from ..core.atomic import save_figure
from ._util import FIGURE, ForceOpt, check_outputs, console, handles_errors, load, print_json
from .app import ChainArg, app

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


@app.command()
@handles_errors
def bands(
    chain_file: ChainArg,
    png: Annotated[Path, typer.Option(help="Band diagram to write.")] = Path("bands.png"),
    as_json: Annotated[bool, typer.Option("--json", help="Machine-readable output.")] = False,
    force: ForceOpt = False,
) -> None:
    """The repeating cell, its equivalent lattice (the paper's Table 1), the band gaps of the
    large-payload lattice and of the finite chain, and the band diagram."""
    from ..lattice.bands import dispersion
    from ..lattice.maps import finite_gaps

    check_outputs({"--png": (png, FIGURE)}, force=force, inputs=[chain_file])
    chain = load(chain_file)
    lat = chain.equivalent_lattice()
    disp = dispersion(lat)
    fg = finite_gaps(chain)
    fig = disp.plot()
    ax = fig.axes[0]
    for i, (lo, hi) in enumerate(fg.edges):
        label = f"finite chain (n = {chain.n}) gap edges" if i == 0 else None
        ax.axhline(lo / chain.omega0, color="C3", ls=":", lw=1, label=label)
        ax.axhline(hi / chain.omega0, color="C3", ls=":", lw=1)
    for i, w in enumerate(fg.truncation_modes):
        label = "truncation mode" if i == 0 else None
        ax.axhline(w / chain.omega0, color="C2", ls="-.", lw=1, label=label)
    ax.legend(fontsize="small", loc="lower right")
    save_figure(fig, png)
    summary = lat.summary()
    lattice_gaps = _gap_rows(disp.gaps, chain.omega0)
    chain_gaps = _gap_rows(fg.edges, chain.omega0)
    trunc = [float(x) for x in fg.truncation_modes]
    if as_json:
        print_json(
            {
                "chain": chain.to_dict(),
                "omega0": chain.omega0,
                "lattice": summary,
                "lattice_gaps": lattice_gaps,
                "finite_chain_gaps": chain_gaps,
                "truncation_modes_rad_s": trunc,
                "png": str(png),
            }
        )
        return
    from rich.table import Table

    con = console()
    con.print(
        f"[bold]{chain.name or 'chain'}[/bold]: {chain.n} links, cell of {lat.period} "
        f"link(s), omega0 = {chain.omega0:.6g} rad/s"
    )
    con.print(
        f"equivalent lattice: {summary['classification']}, "
        f"boundaries {summary['boundary_conditions']}"
    )
    con.print(
        "  cell masses / m:          " + ", ".join(f"{x:.4g}" for x in summary["cell_masses"])
    )
    con.print(
        "  cell springs / m w0^2:    " + ", ".join(f"{x:.4g}" for x in summary["cell_springs"])
    )
    con.print(
        "  cell foundation / m w0^2: " + ", ".join(f"{x:.4g}" for x in summary["cell_foundation"])
    )
    con.print(
        "  boundary springs / m w0^2: " + ", ".join(f"{x:.4g}" for x in summary["boundary_springs"])
    )
    con.print(
        "beaded-string picture (same frequencies): bead masses / m: "
        + ", ".join(f"{x:.4g}" for x in summary["string_cell_masses"])
        + "; springs / m w0^2: "
        + ", ".join(f"{x:.4g}" for x in summary["string_cell_springs"])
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
    con.print(f"wrote {png}")
