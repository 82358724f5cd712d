"""CLI command ``frf``: frequency responses."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from ..core.atomic import save_figure
from ..frequency.frf import frequency_response
from ..report.format import db_level
from ._options import (
    DATA_SUFFIXES,
    FIGURE_SUFFIXES,
    AlphaOpt,
    BetaOpt,
    DragOpt,
    InputOpt,
    JointOpt,
    MassesOpt,
    ZetaOpt,
    api_default,
    check_outputs,
    make_damping,
    out_console,
    progress_bar,
    require_drag_support,
)
from ._util import ForceOpt, finite, frequency_option, handles_errors, load, print_json
from .app import ChainArg, command

__all__ = ["frf"]

#: The API's defaults (``frequency_response``), so that the options default the same.
_API = {k: api_default(frequency_response, k) for k in ("output", "masses", "input")}


@command()
@handles_errors
def frf(
    chain_file: ChainArg,
    output: Annotated[
        str,
        typer.Option(
            help="What is measured: angle (rad), offset (m, behind the cart), position "
            "(absolute, m) or acceleration (ratio to the cart's)."
        ),
    ] = _API["output"],
    masses: MassesOpt = _API["masses"],
    input_: InputOpt = _API["input"],
    f_from: Annotated[float, typer.Option("--from", help="Lowest frequency.")] = 0.1,
    f_to: Annotated[float, typer.Option("--to", help="Highest frequency.")] = 40.0,
    unit: Annotated[str, typer.Option(help="Frequency unit: hz, rad/s or Omega.")] = "hz",
    points: Annotated[int, typer.Option(help="Number of frequencies.")] = 2000,
    log: Annotated[bool, typer.Option("--log", help="Logarithmic frequency spacing.")] = False,
    joint_damping: JointOpt = 0.0,
    drag: DragOpt = "0",
    alpha: AlphaOpt = 0.0,
    beta: BetaOpt = 0.0,
    zeta: ZetaOpt = 0.0,
    equivalent: Annotated[
        bool, typer.Option("--equivalent", help="The large-payload equivalent system.")
    ] = False,
    threshold_db: Annotated[
        float, typer.Option(help="Report bands isolated below this level (dB).")
    ] = -20.0,
    png: Annotated[Path, typer.Option(help="Figure to write (.png, .pdf, .svg).")] = Path(
        "frf.png"
    ),
    data: Annotated[Path, typer.Option(help="Data file to write (.nc or .csv).")] = Path("frf.nc"),
    as_json: Annotated[bool, typer.Option("--json", help="Print a JSON summary.")] = False,
    force: ForceOpt = False,
) -> None:
    """Frequency response from the cart to masses of a chain.

    Writes a figure and a data file and lists the frequency bands where the last mass asked
    for stays below --threshold-db.
    """
    from ..core.errors import ParameterError
    from ..core.units import MEMORY_LIMIT_BYTES

    check_outputs(
        [("--png", png, FIGURE_SUFFIXES), ("--data", data, DATA_SUFFIXES)],
        inputs=[chain_file],
        force=force,
    )
    threshold_db = finite("--threshold-db", threshold_db)
    chain = load(chain_file)
    f_from = frequency_option("--from", f_from, unit, chain.omega0)
    f_to = frequency_option("--to", f_to, unit, chain.omega0)
    max_points = MEMORY_LIMIT_BYTES // 64
    if not 2 <= points <= max_points:
        raise ParameterError("--points", f"an integer from 2 to {max_points}", points)
    if not (0 <= f_from < f_to):
        raise ParameterError("--from/--to", "0 <= from < to", (f_from, f_to))
    if log:
        if f_from <= 0:
            raise ParameterError("--from", "> 0 with --log", f_from)
        freqs = np.geomspace(f_from, f_to, points)
    else:
        freqs = np.linspace(f_from, f_to, points)
    damping = make_damping(joint_damping, alpha, beta, zeta, drag)
    require_drag_support(damping, "frf")
    with progress_bar("frequency response", points, enabled=not as_json) as update:
        res = chain.frequency_response(
            freqs,
            unit=unit,
            output=output,
            masses=masses,
            input=input_,
            damping=damping,
            equivalent=equivalent,
            progress=update,
        )
    res.save(data)
    save_figure(res.plot(), png)
    bands = res.isolation_bands(threshold_db)
    if as_json:
        print_json(
            {
                "chain": chain.to_dict(),
                "output": res.output,
                "input": res.input,
                "response_unit": res.response_unit,
                "unit": res.unit,
                "masses": res.masses.tolist(),
                "isolation_bands": [b.to_dict() for b in bands],
                "threshold_db": threshold_db,
                "png": str(png),
                "data": str(data),
            }
        )
        return
    con = out_console()
    con.print(f"{res!r}")
    con.print(f"wrote {png} and {data}")
    label = f"mass {res.masses[-1]}"
    level = db_level(threshold_db, res.response_unit)
    if bands:
        text = ", ".join(f"{lo:.4g}-{hi:.4g}" for lo, hi in bands)
        con.print(f"{label} is below {level} in: {text} {res.unit}")
    else:
        con.print(f"{label} is nowhere below {level} in this range")
