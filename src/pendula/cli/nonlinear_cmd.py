"""CLI command ``nonlinear``: steady states of the nonlinear chain at several cart
amplitudes (harmonic balance), and optionally the isolation limit over a band."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from ..core.errors import ParameterError
from ._options import (
    DATA_SUFFIXES,
    FIGURE_SUFFIXES,
    DragOpt,
    JointOpt,
    check_outputs,
    make_damping,
    out_console,
)
from ._util import ForceOpt, finite, frequency_option, handles_errors, load, print_json
from .app import ChainArg, command

__all__ = ["nonlinear", "parse_lengths"]

_SCALE = {"m": 1.0, "cm": 1e-2, "mm": 1e-3, "um": 1e-6}


def parse_lengths(text: str, name: str = "--amplitudes") -> list[float]:
    """``"1mm,1cm,0.05"`` -> [0.001, 0.01, 0.05] (m; units m, cm, mm, um).

    >>> parse_lengths("1mm, 2.5cm,0.1")
    [0.001, 0.025, 0.1]
    """
    out = []
    for part in str(text).split(","):
        p = part.strip().lower()
        if not p:
            continue
        unit = next((u for u in ("mm", "cm", "um", "m") if p.endswith(u)), "")
        try:
            x = float(p[: len(p) - len(unit)]) * _SCALE.get(unit, 1.0)
        except ValueError:
            raise ParameterError(
                name, "lengths such as '1mm,1cm,0.05' (m, cm, mm, um)", text
            ) from None
        if not (np.isfinite(x) and x > 0):
            raise ParameterError(name, "lengths > 0", text)
        out.append(round(x, 15))
    if not out:
        raise ParameterError(name, "at least one length such as '1mm'", text)
    return out


@command()
@handles_errors
def nonlinear(
    chain_file: ChainArg,
    amplitudes: Annotated[
        str, typer.Option(help="Cart amplitudes, e.g. '1mm,1cm,5cm' (m, cm, mm, um).")
    ] = "1mm,1cm",
    f_from: Annotated[float, typer.Option("--from", help="Lowest frequency.")] = 0.5,
    f_to: Annotated[float, typer.Option("--to", help="Highest frequency.")] = 5.0,
    unit: Annotated[str, typer.Option(help="Frequency unit: hz, rad/s or Omega.")] = "hz",
    points: Annotated[int, typer.Option(help="Frequency grid (the steps' bound).")] = 50,
    harmonics: Annotated[int, typer.Option(help="Harmonics of the balance.")] = 5,
    joint_damping: JointOpt = 0.0,
    drag: DragOpt = "0",
    threshold_db: Annotated[
        float | None,
        typer.Option(help="Also find the isolation limit over --from..--to below this (dB)."),
    ] = None,
    stability: Annotated[
        bool,
        typer.Option(
            "--stability",
            help="With --threshold-db, an unstable steady state in the range fails too "
            "(checked at the branch's points: a narrower tongue is missed).",
        ),
    ] = False,
    at: Annotated[
        float | None,
        typer.Option(
            help="Instead, trace in amplitude at this one frequency (in --unit), "
            "from the smallest to the largest of --amplitudes."
        ),
    ] = None,
    png: Annotated[Path, typer.Option(help="Figure to write (.png, .pdf, .svg).")] = Path(
        "nonlinear.png"
    ),
    data: Annotated[Path, typer.Option(help="Data file to write (.nc or .csv).")] = Path(
        "nonlinear.nc"
    ),
    edges: Annotated[
        Path | None,
        typer.Option(
            help="Also write the gap edges against amplitude (a figure) for the "
            "chain's band gap within --from..--to."
        ),
    ] = None,
    edge_angle: Annotated[
        float, typer.Option(help="Largest link angle of the --edges figure, rad.")
    ] = 3e-3,
    as_json: Annotated[bool, typer.Option("--json", help="Print a JSON summary.")] = False,
    force: ForceOpt = False,
) -> None:
    """Nonlinear frequency responses of the payload at several cart amplitudes.

    Traces the periodic steady states of the full nonlinear chain by harmonic balance and
    continuation from --from to --to at each amplitude, through folds; writes the levels
    (unstable branches dashed) and the data, and prints the folds and the worst level of
    each amplitude. With --threshold-db it also finds the largest cart amplitude for which
    the payload stays below that level over the whole range (with --stability, and stable
    there). With --edges it writes the
    gap's edges against amplitude: the backbones (free oscillations) of the finite chain's
    modes on either side of its band gap, beside the infinite chain's Bloch lower edge.
    With --at F it traces the steady state at the one frequency F against the cart's
    amplitude instead (from the smallest to the largest of --amplitudes, through folds:
    where the shake's level jumps).
    """
    from ..nonlinear import isolation_limit, nonlinear_frequency_response

    outputs = [("--png", png, FIGURE_SUFFIXES), ("--data", data, DATA_SUFFIXES)]
    if edges is not None:
        outputs.append(("--edges", edges, FIGURE_SUFFIXES))
    if not (np.isfinite(edge_angle) and 1e-4 < edge_angle < 1.0):
        raise ParameterError("--edge-angle", "a link angle in (1e-4, 1) rad", edge_angle)
    check_outputs(
        outputs,
        inputs=[chain_file],
        force=force,
    )
    amps = parse_lengths(amplitudes)
    thr = None if threshold_db is None else finite("--threshold-db", threshold_db)
    if stability and thr is None:
        raise ParameterError(
            "--stability", "used with --threshold-db (it counts in the isolation limit)"
        )
    chain = load(chain_file)
    if at is not None:
        if thr is not None:
            raise ParameterError("--at", "not with --threshold-db (one frequency, no band)", at)
        if edges is not None:
            raise ParameterError("--at", "not with --edges (one frequency, no band)", at)
        _amplitude_response(chain, at, amps, unit, harmonics, joint_damping, drag, png, data,
                            as_json)  # fmt: skip
        return
    lo = frequency_option("--from", f_from, unit, chain.omega0)
    hi = frequency_option("--to", f_to, unit, chain.omega0)
    if not 0 < lo < hi:
        raise ParameterError("--from/--to", "0 < from < to", (lo, hi))
    if not 2 <= points <= 10_000:
        raise ParameterError("--points", "an integer from 2 to 10000", points)
    damping = make_damping(joint_damping, 0.0, 0.0, 0.0, drag)
    gap_modes = None if edges is None else _gap_modes(chain, lo, hi, unit)
    resp = nonlinear_frequency_response(
        chain, np.linspace(lo, hi, points), amps, harmonics=harmonics, unit=unit,
        damping=damping,
    )  # fmt: skip
    limit = None
    if thr is not None:
        limit = isolation_limit(chain, (lo, hi), thr, unit=unit, harmonics=harmonics,
                                damping=damping, points=points, stability=stability)  # fmt: skip
    from ..core.atomic import save_figure

    save_figure(resp.plot(), png)
    resp.save(data)
    edge_rows = None
    if edges is not None and gap_modes is not None:
        edge_rows = _write_edges(chain, gap_modes, edge_angle, harmonics, unit, edges)
    worst, where = resp.worst(lo, hi)
    rows: list[dict[str, Any]] = [
        {
            "amplitude_m": b.amplitude,
            "points": int(b.omega.size),
            "folds": [float(f) for f in b.fold_frequencies],
            "unstable_points": int((~b.stable).sum()) if b.stability_known else None,
            "worst_total_db": float(20 * np.log10(w)),
            "worst_at": float(f),
            "min_tension_ratio": float(b.min_tension.min()),
        }
        for b, w, f in zip(resp.branches, worst, where, strict=True)
    ]
    lim = None
    if limit is not None:
        lim = {
            "threshold_db": limit.threshold_db,
            "limit_m": limit.amplitude,
            "failed": limit.failed,
            "failure_m": limit.failure_amplitude if limit.failed else None,
            "failure_at": limit.failure_frequency if limit.failed else None,
            "failure_is_fold": limit.failed_at_fold,
            "failure_cause": limit.failure_cause or None,
            "stability": limit.stability,
        }
    if as_json:
        print_json({"chain": chain.to_dict(), "unit": unit, "harmonics": harmonics,
                    "amplitudes": rows, "isolation_limit": lim, "gap_edges": edge_rows,
                    "png": str(png), "data": str(data)})  # fmt: skip
        return
    con = out_console()
    con.print(f"[bold]{chain.name or 'chain'}[/bold]: {chain.n} links, {harmonics} harmonics, "
              f"{lo:g}..{hi:g} {unit}")  # fmt: skip
    for r in rows:
        folds = ", ".join(f"{f:.4g}" for f in r["folds"]) or "none"
        unst = "" if r["unstable_points"] is None else f", {r['unstable_points']} unstable points"
        con.print(f"  A = {r['amplitude_m']:.4g} m: worst {r['worst_total_db']:.2f} dB at "
                  f"{r['worst_at']:.4g} {unit}; folds at {folds}{unst}")  # fmt: skip
    if limit is not None:
        con.print(f"isolation limit below {limit.threshold_db:g} dB: {limit.amplitude:.4g} m"
                  + (f" (fails at {limit.failure_amplitude:.4g} m near "
                     f"{limit.failure_frequency:.4g} {unit}"
                     + (", a fold: the response jumps there)" if limit.failed_at_fold else
                        ", an unstable steady state: the chain leaves it)"
                        if limit.failed_unstable else ")")
                     if limit.failed else
                     " (no failure found up to half the chain's length)"))  # fmt: skip
    if edge_rows is not None:
        e = edge_rows
        con.print(f"gap edges at {e['angles_rad'][-1]:.3g} rad: mode {e['lower_mode']} "
                  f"{e['lower'][0]:.4g} -> {e['lower'][-1]:.4g}, mode {e['upper_mode']} "
                  f"{e['upper'][0]:.4g} -> {e['upper'][-1]:.4g} {unit}")  # fmt: skip
    con.print(f"wrote {png} and {data}" + (f" and {edges}" if edges is not None else ""))


def _gap_modes(chain: Any, lo: float, hi: float, unit: str) -> tuple[int, int, int]:
    """The gap (1-based) of the chain's lattice overlapping ``lo..hi`` (in ``unit``) and
    the finite chain's modes on either side of its middle (1-based), else one line."""
    from ..core.units import to_rad_s

    lo, hi = (float(x) for x in to_rad_s([lo, hi], unit, chain.omega0))
    gaps = [(i, g) for i, g in enumerate(chain.band_gaps(), start=1) if g[0] < hi and g[1] > lo]
    if not gaps:
        raise ParameterError("--edges", "a chain with a band gap within --from..--to")
    k, (g_lo, g_hi) = gaps[0]
    w = np.sort(chain.modes().omega)
    below = int(np.count_nonzero(w < 0.5 * (g_lo + g_hi)))
    if not 0 < below < w.size:
        raise ParameterError("--edges", "a gap with modes on both sides")
    return k, below, below + 1


def _write_edges(chain: Any, modes: tuple[int, int, int], top: float, harmonics: int,
                 unit: str, path: Path) -> dict[str, Any]:  # fmt: skip
    from ..core.atomic import save_figure
    from ..nonlinear import backbone
    from ..plotting.nonlinear import plot_gap_edges

    gap, m_lo, m_hi = modes
    angles = np.geomspace(1e-4, top, 8)
    low = backbone(chain, angles, mode=m_lo, harmonics=max(harmonics, 9), unit=unit)
    high = backbone(chain, angles, mode=m_hi, harmonics=max(harmonics, 9), unit=unit)
    bloch = None
    try:
        from ..nonlinear import bloch_gap_edges

        bloch = bloch_gap_edges(chain, angles, gap=gap, harmonics=max(harmonics, 9), unit=unit)
    except ParameterError:  # no repeating cell of two links or more: the finite chain alone
        pass
    save_figure(plot_gap_edges(low, high, bloch), path)
    return {
        "angles_rad": angles.tolist(), "lower_mode": m_lo, "upper_mode": m_hi,
        "lower": low.frequencies.tolist(), "upper": high.frequencies.tolist(),
        "bloch_lower": None if bloch is None else bloch.frequencies.tolist(),
    }  # fmt: skip


def _amplitude_response(chain: Any, at: float, amps: list[float], unit: str, harmonics: int,
                        joint_damping: float, drag: str, png: Path, data: Path,
                        as_json: bool) -> None:  # fmt: skip
    """``--at F``: the steady state at one frequency against the cart's amplitude."""
    from ..core.atomic import save_figure
    from ..nonlinear import nonlinear_amplitude_response

    f = frequency_option("--at", at, unit, chain.omega0)
    if f <= 0:
        raise ParameterError("--at", "a frequency > 0", at)
    grid = sorted(set(amps))
    if len(grid) < 2:
        raise ParameterError("--amplitudes", "at least 2 different amplitudes with --at", amps)
    damping = make_damping(joint_damping, 0.0, 0.0, 0.0, drag)
    resp = nonlinear_amplitude_response(chain, f, grid, harmonics=harmonics, unit=unit,
                                        damping=damping)  # fmt: skip
    save_figure(resp.plot(), png)
    resp.save(data)
    k = int(np.argmax(resp.total))
    folds_m = [float(a) for a in resp.fold_amplitudes]
    row: dict[str, Any] = {
        "frequency": resp.frequency,
        "points": int(resp.amplitudes.size),
        "folds_m": folds_m,
        "unstable_points": int((~resp.stable).sum()) if resp.stability_known else None,
        "worst_total_db": float(resp.total_db[k]),
        "worst_at_m": float(resp.amplitudes[k]),
        "min_tension_ratio": float(resp.min_tension.min()),
    }
    if as_json:
        print_json({"chain": chain.to_dict(), "unit": unit, "harmonics": harmonics,
                    "amplitude_response": row, "png": str(png), "data": str(data)})  # fmt: skip
        return
    con = out_console()
    folds = ", ".join(f"{a:.4g} m" for a in folds_m) or "none"
    unst = "" if row["unstable_points"] is None else f", {row['unstable_points']} unstable points"
    con.print(f"[bold]{chain.name or 'chain'}[/bold]: {chain.n} links, {harmonics} harmonics, "
              f"at {f:g} {unit}, A {grid[0]:g}..{grid[-1]:g} m")  # fmt: skip
    con.print(f"  worst {row['worst_total_db']:.2f} dB at A = {row['worst_at_m']:.4g} m; "
              f"folds at {folds}{unst}")  # fmt: skip
    con.print(f"wrote {png} and {data}")
