"""CLI command ``move``: an unshaped and a shaped (and a time-optimal) move compared."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from ..core.atomic import save_figure
from ..core.errors import ParameterError, PendulaError
from ._options import FIGURE_SUFFIXES, ScaleOpt, check_outputs, out_console
from ._util import ForceOpt, check_scale, handles_errors, load, positive, print_json
from .app import ChainArg, command

__all__ = ["move", "parse_range"]

SHAPERS = ("zv", "zvd", "zvdd", "ei", "ei2", "none")


def parse_range(text: str | None) -> tuple[float, float] | None:
    """``"50:200"`` -> ``(50.0, 200.0)`` (payload masses in kg, 0 <= low < high)."""
    if text is None:
        return None
    parts = text.split(":")
    allowed = "LOW:HIGH payload masses in kg, 0 <= LOW < HIGH (e.g. 50:200)"
    if len(parts) != 2:
        raise ParameterError("--payload-range", allowed, text)
    try:
        lo, hi = (float(p) for p in parts)
    except ValueError:
        raise ParameterError("--payload-range", allowed, text) from None
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 <= lo < hi):
        raise ParameterError("--payload-range", allowed, text)
    return lo, hi


def _remedy(core: str) -> str:
    """What the command's options can do about a refusal (the API's remedies name its
    arguments, which ``pendula move`` does not have)."""
    if core.startswith("simulate:"):
        return "shorten the move (a smaller --distance, or a larger --v-max / --a-max)"
    if "impulses" in core:
        return "use --shaper zv (the fewest impulses per mode) or --shaper none"
    return "use --no-optimal, or shorten the move (a smaller --distance, a larger --v-max)"


@command()
@handles_errors
def move(
    chain_file: ChainArg,
    distance: Annotated[float, typer.Option(help="Travel of the cart, m.")] = 2.0,
    v_max: Annotated[float, typer.Option("--v-max", help="Speed limit, m/s.")] = 0.5,
    a_max: Annotated[float, typer.Option("--a-max", help="Acceleration limit, m/s^2.")] = 0.5,
    shaper: Annotated[str, typer.Option(help=f"One of {', '.join(SHAPERS)}.")] = "zvd",
    optimal: Annotated[
        bool, typer.Option("--optimal/--no-optimal", help="Also the minimum-time move.")
    ] = True,
    payload_range: Annotated[
        str | None,
        typer.Option("--payload-range", help="LOW:HIGH kg: residual sway over this payload range."),
    ] = None,
    nonlinear: Annotated[
        bool, typer.Option("--nonlinear", help="Also the nonlinear simulation's residual.")
    ] = False,
    png: Annotated[
        Path | None,
        typer.Option(
            help="Figure to write (.png, .pdf, .svg); default move.png, none with --json."
        ),
    ] = None,
    animate: Annotated[
        Path | None,
        typer.Option(help="GIF of the unshaped and shaped moves side by side (.gif)."),
    ] = None,
    scale: ScaleOpt = "auto",
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON only.")] = False,
    force: ForceOpt = False,
) -> None:
    """Move the cart over --distance within --v-max and --a-max: the unshaped trapezoidal
    move, the same move through a shaper designed from the chain's modes (every mode with
    more than 1 % of the unshaped move's residual payload sway), and the minimum-time move
    cancelling the same modes. Prints each move's time and residual payload sway (exact
    modal sum and linear simulation) and writes the trajectories and the payload sway."""
    from ..motion.chain_shapers import payload_sensitivity
    from ..motion.move import plan_moves
    from ..time.excitations import PointToPoint

    d = positive("--distance", distance)
    vm = positive("--v-max", v_max)
    am = positive("--a-max", a_max)
    if shaper not in SHAPERS:
        raise ParameterError("--shaper", f"one of {', '.join(SHAPERS)}", shaper)
    prange = parse_range(payload_range)
    scale_value = check_scale(scale)
    if png is None and not as_json:
        png = Path("move.png")
    check_outputs(
        [("--png", png, FIGURE_SUFFIXES), ("--animate", animate, (".gif",))],
        inputs=[chain_file],
        force=force,
    )
    chain = load(chain_file)
    kinds = () if shaper == "none" else (shaper,)
    try:
        res = plan_moves(chain, d, vm, am, shapers=kinds, optimal=optimal, nonlinear=nonlinear)
    except PendulaError as exc:
        if exc.core is None:
            raise
        raise PendulaError(f"{exc.core}; {_remedy(exc.core)}") from None
    rows = res.rows()
    sens = None
    if prange is not None:
        from ..motion.move import Shaper

        base = PointToPoint(d, vm, am)
        name = kinds[0] if kinds else None
        pl = np.linspace(prange[0], prange[1], 7)
        if name is not None:
            s = Shaper.for_chain(chain, name, excitation=base)
            sens = payload_sensitivity(chain, s.apply(base), base, pl)
    if png is not None:
        fig = res.plot()
        save_figure(fig, png)
    if animate is not None:
        from ..plotting.motion import animate_moves
        from ..time.simulate import simulate

        t = np.linspace(0.0, float(res.t[-1]), 20 * int(res.t[-1]) + 2)
        sims = {name: simulate(chain, t, mv) for name, mv in res.excitations.items()}
        animate_moves(sims, str(animate), scale=scale_value)
    if as_json:
        out = {
            "chain": chain.to_dict(),
            "moves": rows,
            "png": None if png is None else str(png),
            "animate": None if animate is None else str(animate),
        }
        if sens is not None:
            out["payload_sensitivity"] = {
                "payload_kg": sens.payloads.tolist(),
                "residual_percent": (100 * sens.ratio).tolist(),
            }
        print_json(out)
        return
    con = out_console()
    con.print(
        f"[bold]{chain.name or 'chain'}[/bold]: {chain.n} links, payload {chain.payload:g} kg"
    )
    con.print(f"{'move':<12}{'time (s)':>10}{'penalty':>10}{'residual (m)':>14}{'%':>10}")
    for r in rows:
        con.print(
            f"{r['move']:<12}{r['duration_s']:>10.3f}{r['penalty_s']:>10.3f}"
            f"{r['residual_payload_m']:>14.3e}{r['residual_percent']:>10.3g}"
            + (
                f"   nonlinear {r['residual_nonlinear_percent']:.3g} %"
                if "residual_nonlinear_percent" in r
                else ""
            )
        )
    if sens is not None:
        con.print(f"{shaper} designed at {chain.payload:g} kg, residual over the payload range:")
        for m, q in zip(sens.payloads, sens.ratio, strict=True):
            con.print(f"  {m:8.1f} kg  {100 * q:8.3g} %")
    for p in (png, animate):
        if p is not None:
            con.print(f"wrote {p}")
