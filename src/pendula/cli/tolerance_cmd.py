"""CLI command ``tolerance``: Monte Carlo robustness of a chain to its parts' tolerances."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from ..core import validate
from ..core.errors import ParameterError
from ._options import FIGURE_SUFFIXES, DragOpt, JointOpt, check_outputs, make_damping, out_console
from ._util import ForceOpt, finite, frequency_option, handles_errors, load, print_json
from .app import ChainArg, command

__all__ = ["tolerance", "parse_fraction", "parse_band"]


def parse_fraction(name: str, text: str) -> float:
    """``"2%"`` -> 0.02, ``"0.02"`` -> 0.02; finite and >= 0.

    >>> parse_fraction("--mass-tol", "2%"), parse_fraction("--mass-tol", "0.01")
    (0.02, 0.01)
    """
    allowed = "a fraction such as 0.02 or a percentage such as 2%"
    s = str(text).strip()
    pct = s.endswith("%")
    try:
        x = float(s[:-1] if pct else s)
    except ValueError:
        raise ParameterError(name, allowed, text) from None
    if pct:
        x /= 100.0
    if not math.isfinite(x) or x < 0:
        raise ParameterError(name, allowed + " (>= 0)", text)
    if not pct and x >= 1:  # "2" meant as a percentage: say how to write it
        raise ParameterError(name, f"a fraction below 1 (for {s} % write {s}%)", text)
    return round(x, 15)


def parse_band(text: str) -> tuple[float, float]:
    """``"3:8"`` -> (3.0, 8.0).

    >>> parse_band("3:8")
    (3.0, 8.0)
    """
    allowed = "LOW:HIGH with 0 < LOW < HIGH, such as 3:8"
    parts = str(text).split(":")
    if len(parts) != 2:
        raise ParameterError("--band", allowed, text)
    try:
        lo, hi = (float(p) for p in parts)
    except ValueError:
        raise ParameterError("--band", allowed, text) from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise ParameterError("--band", allowed, text)
    return lo, hi


@command()
@handles_errors
def tolerance(
    chain_file: ChainArg,
    mass_tol: Annotated[
        str, typer.Option("--mass-tol", help="Tolerance of every mass: 2% or 0.02.")
    ] = "0",
    length_tol: Annotated[
        str, typer.Option("--length-tol", help="Tolerance of every length: 1% or 0.01.")
    ] = "0",
    band: Annotated[str, typer.Option(help="The band to isolate, LOW:HIGH in --unit.")] = "",
    unit: Annotated[str, typer.Option(help="Frequency unit: hz, rad/s or Omega.")] = "hz",
    distribution: Annotated[
        str,
        typer.Option(help="uniform (tolerance = half-width) or normal (= standard deviation)."),
    ] = "uniform",
    samples: Annotated[int, typer.Option(help="Monte Carlo samples.")] = 1000,
    seed: Annotated[int, typer.Option(help="Random seed.")] = 0,
    threshold_db: Annotated[
        float | None,
        typer.Option(help="Spec: worst payload level over the band at most this (dB)."),
    ] = None,
    points: Annotated[int, typer.Option(help="Frequencies over the band.")] = 200,
    joint_damping: JointOpt = 0.0,
    drag: DragOpt = "0",
    png: Annotated[
        Path | None,
        typer.Option(help="Histogram figure to write; default tolerance.png, none with --json."),
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print a JSON summary.")] = False,
    force: ForceOpt = False,
) -> None:
    """Monte Carlo robustness of a chain to its parts' tolerances over a band.

    Every sample draws each link's mass and length within its tolerance (the payload is
    kept); prints the percentiles of the worst payload acceleration over the band (dB) and
    of the gap edges, the yield against --threshold-db and the most sensitive parts, and
    writes histograms. A sample with a natural frequency inside the band has an infinite
    worst level (undamped).
    """
    from ..core.atomic import save_figure
    from ..design.analysis.tolerance import tolerance_analysis

    if png is None and not as_json:
        png = Path("tolerance.png")
    check_outputs([("--png", png, FIGURE_SUFFIXES)], inputs=[chain_file], force=force)
    seed = validate.seed("--seed", seed)
    mt = parse_fraction("--mass-tol", mass_tol)
    lt = parse_fraction("--length-tol", length_tol)
    if not band:
        raise ParameterError("--band", "given (it is required): LOW:HIGH, such as 3:8", "nothing")
    lo, hi = parse_band(band)
    if threshold_db is not None:
        threshold_db = finite("--threshold-db", threshold_db)
    if not 1 <= samples <= 10**7:
        raise ParameterError("--samples", "an integer from 1 to 10^7", samples)
    if not 2 <= points <= 10**5:
        raise ParameterError("--points", "an integer from 2 to 10^5", points)
    chain = load(chain_file)
    frequency_option("--band", hi, unit, chain.omega0)
    damping = make_damping(joint_damping, 0.0, 0.0, 0.0, drag)
    res = tolerance_analysis(
        chain, mt, lt, distribution, samples, (lo, hi), unit, seed, damping, threshold_db,
        points,
    )  # fmt: skip
    if png is not None:
        save_figure(res.plot(), png)
    summary = res.summary()
    if as_json:
        summary["png"] = None if png is None else str(png)
        print_json(summary)
        return
    con = out_console()
    con.print(repr(res))
    for name, pct in res.percentiles().items():
        what = "dB" if name == "worst_db" else res.unit
        con.print(
            f"  {name:<12} " + "  ".join(f"p{p:g} {x:.5g}" for p, x in pct.items()) + f" {what}"
        )
    con.print(f"  nominal worst {res.nominal_worst_db:.4g} dB")
    frac = summary["fraction_with_mode_in_band"]
    if frac:
        con.print(f"  {frac:.1%} of the samples have a natural frequency inside the band")
    if res.yield_fraction is not None:
        con.print(
            f"  yield at {res.threshold_db:g} dB: {res.yield_fraction:.4f} "
            f"(+- {res.yield_stderr:.4f})"
        )
    if summary["most_sensitive"]:
        parts = ", ".join(f"{n} ({s:+.3g} dB per unit)" for n, s in summary["most_sensitive"])
        how = {"gradient": "exact derivatives", "regression": "regression on the samples"}
        con.print(f"  most sensitive ({how[summary['sensitivity_method']]}): " + parts)
    if png is not None:
        con.print(f"wrote {png}")
