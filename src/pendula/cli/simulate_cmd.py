"""CLI command ``simulate``: a time-domain run with a chosen cart excitation."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
import typer

from ..core.atomic import save_figure
from ._options import AlphaOpt, BetaOpt, JointOpt, make_damping, progress_bar
from ._util import (
    ANIMATION,
    DATA,
    FIGURE,
    ForceOpt,
    check_outputs,
    console,
    finite,
    handles_errors,
    input_file,
    load,
    positive,
)
from .app import ChainArg, app

__all__ = ["simulate"]

EXCITATIONS = ("burst", "harmonic", "sweep", "pulse", "move", "csv", "rest")


@app.command()
@handles_errors
def simulate(
    chain_file: ChainArg,
    excitation: Annotated[str, typer.Option(help=f"One of {', '.join(EXCITATIONS)}.")] = "burst",
    f0: Annotated[float, typer.Option(help="Burst/harmonic frequency, or sweep start.")] = 1.0,
    f1: Annotated[float, typer.Option(help="Sweep end frequency.")] = 10.0,
    unit: Annotated[str, typer.Option(help="Unit of f0/f1: hz, rad/s or Omega.")] = "hz",
    cycles: Annotated[float, typer.Option(help="Cycles of the tone burst.")] = 5.0,
    amplitude: Annotated[float, typer.Option(help="Cart amplitude (m); move distance.")] = 1e-3,
    v_max: Annotated[float, typer.Option(help="Move top speed, m/s.")] = 0.5,
    a_max: Annotated[float, typer.Option(help="Move acceleration, m/s^2.")] = 0.5,
    csv: Annotated[Path | None, typer.Option(help="CSV of (t, cart position).")] = None,
    t_end: Annotated[float, typer.Option(help="End time, s.")] = 20.0,
    dt: Annotated[float | None, typer.Option(help="Output step, s (default: auto).")] = None,
    phi0: Annotated[float, typer.Option(help="Initial angle of every link, rad.")] = 0.0,
    nonlinear: Annotated[bool, typer.Option(help="Full nonlinear equations.")] = False,
    joint_damping: JointOpt = 0.0,
    alpha: AlphaOpt = 0.0,
    beta: BetaOpt = 0.0,
    png: Annotated[Path, typer.Option(help="Time history figure.")] = Path("simulation.png"),
    data: Annotated[Path, typer.Option(help="Data file (.nc or .csv).")] = Path("simulation.nc"),
    animate: Annotated[Path | None, typer.Option(help="Write an animation (GIF/MP4).")] = None,
    force: ForceOpt = False,
) -> None:
    """Simulate a chain driven by the cart; write a figure, the data and optionally an
    animation."""
    from ..core.errors import ParameterError
    from ..core.units import MEMORY_LIMIT_BYTES, to_rad_s
    from ..time import excitations as ex

    check_outputs(
        {"--png": (png, FIGURE), "--data": (data, DATA), "--animate": (animate, ANIMATION)},
        force=force,
        inputs=[chain_file, csv],
    )
    if excitation not in EXCITATIONS:
        raise ParameterError("--excitation", f"one of {', '.join(EXCITATIONS)}", excitation)
    t_end = positive("--t-end", t_end)
    if dt is not None and positive("--dt", dt) > t_end:
        raise ParameterError("--dt", f"<= --t-end ({t_end:g} s)", dt)
    for opt, val in (("--f0", f0), ("--f1", f1), ("--cycles", cycles), ("--v-max", v_max)):
        positive(opt, val)
    for opt, val in (("--amplitude", amplitude), ("--a-max", a_max), ("--phi0", phi0)):
        finite(opt, val)
    input_file(csv, "--csv", "CSV file")
    chain = load(chain_file)
    hz0 = float(to_rad_s(f0, unit, chain.omega0)) / (2 * np.pi)
    hz1 = float(to_rad_s(f1, unit, chain.omega0)) / (2 * np.pi)
    exc: ex.Excitation
    if excitation == "burst":
        exc = ex.ToneBurst(f0=hz0, cycles=cycles, amplitude=amplitude)
    elif excitation == "harmonic":
        exc = ex.Harmonic(frequency=hz0, amplitude=amplitude)
    elif excitation == "sweep":
        exc = ex.Sweep(f_start=hz0, f_end=hz1, duration=t_end, amplitude=amplitude)
    elif excitation == "pulse":
        exc = ex.Pulse(f_peak=hz0, amplitude=amplitude)
    elif excitation == "move":
        exc = ex.PointToPoint(distance=amplitude, v_max=v_max, a_max=a_max)
    elif excitation == "csv":
        if csv is None:
            raise ParameterError("--csv", "a CSV file of (t, cart position) with --excitation csv")
        from ..core.validate import numeric_csv

        _, rows = numeric_csv("--csv", csv, min_columns=2, min_rows=4)  # as Sampled.from_csv
        exc = ex.Sampled(rows[:, 0], rows[:, 1])
    else:
        exc = ex.Rest()
    wmax = float(chain.modes(k=chain.n).omega[-1]) if chain.n <= 5000 else chain.omega0 * 4
    step = dt if dt is not None else min(2 * np.pi / wmax / 30, t_end / 200)
    samples = t_end / step + 1
    max_samples = MEMORY_LIMIT_BYTES // (8 * 8 * (chain.n + 1))  # ~8 arrays of (samples, n)
    if samples > max_samples:
        raise ParameterError("--t-end / --dt", f"at most {max_samples} samples", f"{samples:.3g}")
    t = np.arange(int(np.ceil(t_end / step)) + 1) * step
    damping = make_damping(joint_damping, alpha, beta, 0.0)
    with progress_bar("simulating", t.size - 1) as update:
        sim = chain.simulate(
            t,
            exc,
            nonlinear=nonlinear,
            damping=damping,
            phi0=phi0,
            progress=None if nonlinear else update,
        )
    sim.save(data)
    fig = sim.plot(masses="payload")
    save_figure(fig, png)
    con = console()
    con.print(repr(sim))
    con.print(
        f"max |angle| {np.abs(sim.angles).max():.4g} rad; payload sway "
        f"{np.abs(sim.offsets[:, -1]).max():.4g} m; wrote {png} and {data}"
    )
    if sim.nonlinear:
        con.print(f"rod length error {sim.constraint_error():.1e} (relative)")
        if isinstance(exc, ex.Rest) and damping.is_zero:
            con.print(f"energy drift {sim.energy_drift():.2e} (relative)")
    if animate is not None:
        sim.animate(str(animate), fps=25)  # real time, at most 600 frames
        con.print(f"wrote {animate}")
