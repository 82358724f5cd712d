"""CLI commands for frequency responses (``frf``)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from ..core.atomic import save_figure
from ._options import AlphaOpt, BetaOpt, JointOpt, ZetaOpt, make_damping, progress_bar
from ._util import console, handles_errors, load, print_json
from .app import ChainArg, app

__all__ = ["frf"]


@app.command()
@handles_errors
def frf(
    chain_file: ChainArg,
    output: Annotated[
        str, typer.Option(help="Masses: 'payload', 'all' or numbers such as '8,10,12'.")
    ] = "payload",
    quantity: Annotated[
        str, typer.Option(help="angle, offset, position or acceleration (ratio to the cart's).")
    ] = "acceleration",
    input_: Annotated[
        str, typer.Option("--input", help="Cart displacement or acceleration.")
    ] = "displacement",
    f_from: Annotated[float, typer.Option("--from", help="Lowest frequency.")] = 0.1,
    f_to: Annotated[float, typer.Option("--to", help="Highest frequency.")] = 40.0,
    unit: Annotated[str, typer.Option(help="Frequency unit: hz, rad/s or Omega.")] = "hz",
    points: Annotated[int, typer.Option(help="Number of frequencies.")] = 2000,
    log: Annotated[bool, typer.Option(help="Logarithmic frequency spacing.")] = False,
    joint_damping: JointOpt = 0.0,
    alpha: AlphaOpt = 0.0,
    beta: BetaOpt = 0.0,
    zeta: ZetaOpt = 0.0,
    equivalent: Annotated[bool, typer.Option(help="The large-payload equivalent system.")] = False,
    threshold_db: Annotated[
        float, typer.Option(help="Report bands isolated below this level (dB).")
    ] = -20.0,
    png: Annotated[Path, typer.Option(help="Figure to write.")] = Path("frf.png"),
    data: Annotated[Path, typer.Option(help="Data file to write (.nc or .csv).")] = Path("frf.nc"),
    as_json: Annotated[bool, typer.Option("--json", help="Print a JSON summary.")] = False,
) -> None:
    """Frequency response from the cart to masses of a chain: a PNG, a data file, and the
    frequency bands the chain isolates."""
    from ..core.errors import ParameterError

    chain = load(chain_file)
    if points < 2:
        raise ParameterError("--points", "an integer >= 2", points)
    if not (0 <= f_from < f_to):
        raise ParameterError("--from/--to", "0 <= from < to", (f_from, f_to))
    if log:
        if f_from <= 0:
            raise ParameterError("--from", "> 0 with --log", f_from)
        freqs = np.geomspace(f_from, f_to, points)
    else:
        freqs = np.linspace(f_from, f_to, points)
    damping = make_damping(joint_damping, alpha, beta, zeta)
    with progress_bar("frequency response", points, enabled=not as_json) as update:
        res = chain.frequency_response(
            freqs,
            unit=unit,
            output=quantity,
            masses=output,
            input=input_,
            damping=damping,
            equivalent=equivalent,
            progress=update,
        )
    res.save(data)
    fig = res.plot()
    save_figure(fig, png)
    bands = res.isolation_bands(threshold_db)
    if as_json:
        print_json(
            {
                "chain": chain.to_dict(),
                "unit": res.unit,
                "masses": res.masses.tolist(),
                "isolation_bands": [b.to_dict() for b in bands],
                "threshold_db": threshold_db,
                "png": str(png),
                "data": str(data),
            }
        )
        return
    con = console()
    con.print(f"{res!r}")
    con.print(f"wrote {png} and {data}")
    label = f"mass {res.masses[-1]}"
    if bands:
        text = ", ".join(f"{lo:.4g}-{hi:.4g}" for lo, hi in bands)
        con.print(f"{label} is below {threshold_db:g} dB in: {text} {res.unit}")
    else:
        con.print(f"{label} is nowhere below {threshold_db:g} dB in this range")
