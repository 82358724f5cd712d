"""CLI command ``simulate``: a time-domain run with a chosen cart excitation."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import numpy as np
import typer

from ..core.atomic import save_figure
from ..core.results import save_dataset
from ..frequency.frf import parse_masses
from ..plotting.exaggeration import scale_label
from ..plotting.time import SIM_OUTPUTS, plot_simulation
from ._options import (
    ANIMATION_SUFFIXES,
    DATA_SUFFIXES,
    FIGURE_SUFFIXES,
    AlphaOpt,
    BetaOpt,
    DragOpt,
    JointOpt,
    MassesOpt,
    ScaleOpt,
    api_default,
    check_input,
    check_outputs,
    make_damping,
    out_console,
    progress_bar,
    require_drag_support,
)
from ._util import ForceOpt, check_scale, finite, handles_errors, load, positive
from .app import ChainArg, command

__all__ = ["simulate", "reduced_dataset"]

#: The API's defaults (``Simulation.plot`` / ``plot_simulation``).
_API = {k: api_default(plot_simulation, k) for k in ("output", "masses")}

EXCITATIONS = ("burst", "harmonic", "sweep", "pulse", "move", "csv", "rest")


def reduced_dataset(sim: Any, mass_ids: Any, max_samples: int) -> Any:
    """The simulation's dataset with only the masses ``mass_ids`` (1-based) and at most
    ``max_samples`` evenly spaced times (0: all), the first and the stride kept."""
    ds = sim.to_xarray().sel(mass=list(mass_ids))
    nt = sim.t.size
    stride = 1 if max_samples == 0 or nt <= max_samples else -(-nt // max_samples)
    if stride > 1:
        ds = ds.isel(time=slice(None, None, stride))
        ds.attrs["decimated_every"] = stride
    return ds


_FPS = 25  # frames per second of the animation
_FRAMES = 600  # at most this many frames
_PER_PERIOD = 12  # frames per period of the excitation's highest frequency, at least


def _fastest_hz(exc: Any, hz0: float, hz1: float) -> float | None:
    """The excitation's highest frequency, Hz (None: no frequency of its own)."""
    from ..time import excitations as ex

    if isinstance(exc, ex.Sweep):
        return max(hz0, hz1)
    if isinstance(exc, ex.ToneBurst | ex.Harmonic | ex.Pulse):
        return hz0
    return None


def animation_frames(
    t: Any, fps: int, max_frames: int, f_hz: float | None
) -> tuple[int | None, float | None]:
    """The sample step between frames and the last time animated: real time when that
    shows the excitation's frequency ``f_hz`` with at least 12 frames a period (or it has
    none); else slow motion at 12 frames a period, over the first ``max_frames`` frames.
    ``(None, None)``: :func:`~pendula.plotting.time.animate`'s real-time default."""
    if f_hz is None or t.size < 2:
        return None, None
    dt = float(t[1] - t[0])
    if 1.0 / fps <= 1.0 / (_PER_PERIOD * f_hz):
        return None, None
    every = max(1, int(1.0 / (_PER_PERIOD * f_hz * dt)))
    return every, float(t[0]) + every * dt * (max_frames - 1)


@command()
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
    nonlinear: Annotated[
        bool, typer.Option("--nonlinear", help="Full nonlinear equations.")
    ] = False,
    joint_damping: JointOpt = 0.0,
    drag: DragOpt = "0",
    alpha: AlphaOpt = 0.0,
    beta: BetaOpt = 0.0,
    output: Annotated[
        str,
        typer.Option(
            help="What the figure shows: displacement (absolute, from the start, m), angle "
            "(rad), offset (behind the cart, m), position (m) or acceleration (absolute, "
            "m/s^2); displacement, position and acceleration beside the cart's own."
        ),
    ] = _API["output"],
    masses: MassesOpt = _API["masses"],
    max_samples: Annotated[
        int,
        typer.Option(
            help="Keep at most this many time samples in the data file (evenly decimated; "
            "0 keeps every sample)."
        ),
    ] = 2000,
    png: Annotated[Path, typer.Option(help="Time history figure (.png, .pdf, .svg).")] = Path(
        "simulation.png"
    ),
    data: Annotated[
        Path,
        typer.Option(
            help="Data file (.nc or .csv): the masses of --masses, at most --max-samples times."
        ),
    ] = Path("simulation.nc"),
    animate: Annotated[Path | None, typer.Option(help="Write an animation (.gif, .mp4).")] = None,
    scale: ScaleOpt = "auto",
    force: ForceOpt = False,
) -> None:
    """Simulate a chain driven by the cart.

    Writes a figure of --output of --masses against time, a data file (those masses only,
    decimated to at most --max-samples times; --masses all --max-samples 0 keeps
    everything) and optionally an animation.
    """
    from ..core.errors import ParameterError
    from ..core.units import MEMORY_LIMIT_BYTES, to_rad_s
    from ..time import excitations as ex

    if excitation not in EXCITATIONS:
        raise ParameterError("--excitation", f"one of {', '.join(EXCITATIONS)}", excitation)
    check_outputs(
        [
            ("--png", png, FIGURE_SUFFIXES),
            ("--data", data, DATA_SUFFIXES),
            ("--animate", animate, ANIMATION_SUFFIXES),
        ],
        inputs=[chain_file, csv],
        force=force,
    )
    if excitation == "csv":
        if csv is None:
            raise ParameterError("--csv", "a CSV file of (t, cart position) with --excitation csv")
        check_input(csv, "--csv")
    scale_value = check_scale(scale)
    if output not in SIM_OUTPUTS:
        raise ParameterError("--output", f"one of {', '.join(SIM_OUTPUTS)}", output)
    if max_samples < 0 or max_samples == 1:
        raise ParameterError("--max-samples", "0 (keep all) or an integer >= 2", max_samples)
    t_end = positive("--t-end", t_end)
    if dt is not None and positive("--dt", dt) > t_end:
        raise ParameterError("--dt", f"<= --t-end ({t_end:g} s)", dt)
    for opt, val in (("--f0", f0), ("--f1", f1), ("--cycles", cycles), ("--v-max", v_max)):
        positive(opt, val)
    for opt, val in (("--amplitude", amplitude), ("--a-max", a_max), ("--phi0", phi0)):
        finite(opt, val)
    chain = load(chain_file)
    mass_ids = parse_masses(masses, chain.n)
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
        from ..core.validate import numeric_csv

        assert csv is not None
        _, rows = numeric_csv("--csv", csv, min_columns=2, min_rows=4)  # as Sampled.from_csv
        exc = ex.Sampled(rows[:, 0], rows[:, 1])
    else:
        exc = ex.Rest()
    wmax = float(chain.modes(k=chain.n).omega[-1]) if chain.n <= 5000 else chain.omega0 * 4
    step = dt if dt is not None else min(2 * np.pi / wmax / 30, t_end / 200)
    samples = t_end / step + 1
    most = MEMORY_LIMIT_BYTES // (8 * 8 * (chain.n + 1))  # ~8 arrays of (samples, n)
    if samples > most:
        raise ParameterError("--t-end / --dt", f"at most {most} samples", f"{samples:.3g}")
    t = np.arange(int(np.ceil(t_end / step)) + 1) * step
    damping = make_damping(joint_damping, alpha, beta, 0.0, drag)
    require_drag_support(damping, "simulate")
    with progress_bar("simulating", t.size - 1) as update:
        sim = chain.simulate(
            t,
            exc,
            nonlinear=nonlinear,
            damping=damping,
            phi0=phi0,
            progress=None if nonlinear else update,
        )
    stored = reduced_dataset(sim, mass_ids, max_samples)
    save_dataset(stored, data)
    spectra = isinstance(exc, ex.ToneBurst | ex.Pulse)
    gaps_hz = None
    if spectra and chain.n <= 5000:
        from ..lattice.maps import finite_gaps

        gaps_hz = [(lo / (2 * np.pi), hi / (2 * np.pi)) for lo, hi in finite_gaps(chain).edges]
    fig = plot_simulation(
        sim,
        masses=mass_ids.tolist(),
        output=output,
        spectra=spectra,
        gaps_hz=gaps_hz,
        mark_hz=hz0 if spectra else None,
    )
    save_figure(fig, png)
    con = out_console()
    con.print(repr(sim))
    con.print(
        f"max |angle| {np.abs(sim.angles).max():.4g} rad; payload sway "
        f"{np.abs(sim.offsets[:, -1]).max():.4g} m"
    )
    con.print(
        f"wrote {png} and {data} ({stored.sizes['time']} of {sim.t.size} samples, "
        f"{stored.sizes['mass']} of {chain.n} masses)"
    )
    if sim.nonlinear:
        con.print(f"rod length error {sim.constraint_error():.1e} (relative)")
        if isinstance(exc, ex.Rest) and damping.is_zero:
            con.print(f"energy drift {sim.energy_drift():.2e} (relative)")
    if animate is not None:
        from ..plotting.time import animation_scale

        factor = animation_scale(sim, scale_value)
        every, t_max = animation_frames(sim.t, _FPS, _FRAMES, _fastest_hz(exc, hz0, hz1))
        sim.animate(str(animate), fps=_FPS, scale=factor, every=every, t_max=t_max)
        played = (t_max if t_max is not None else float(sim.t[-1])) - float(sim.t[0])
        con.print(f"wrote {animate} ({scale_label(factor)}, the first {played:.3g} s)")
