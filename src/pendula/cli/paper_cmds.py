"""CLI commands ``reproduce`` (the paper), ``experiment`` and ``analyze`` (a user's chain)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from ..report.format import fmt
from ._options import (
    FIGURE_SUFFIXES,
    InputOpt,
    MassesOpt,
    api_default,
    check_input,
    check_outputs,
    out_console,
)
from ._util import (
    ForceOpt,
    finite,
    handles_errors,
    load,
    number,
    output_folder,
    positive,
    print_json,
)
from .app import ChainArg, command

__all__ = ["reproduce", "experiment", "analyze", "MEASURED_FORMAT"]

#: The measured-data CSV format (``--measured``), as the help shows it.
MEASURED_FORMAT = (
    "Measured FRF CSV: comma-separated, one row per frequency, an optional header line; "
    "columns 'frequency_hz, magnitude' (linear ratio of the mass's to the cart's "
    "acceleration), 'frequency_hz, magnitude_db' (the header must contain 'db'), or "
    "'frequency_hz, real, imag' (complex ratio); at least two rows."
)


#: The figures (and data files) ``analyze`` writes besides report.md and report.html.
ANALYZE_PANELS = ("modes", "bands", "frf")


def _out_dir(
    out: Path, force: bool, panels: list[str] | tuple[str, ...], inputs: list[Path | None]
) -> None:
    """The --out folder: a folder (or a new name) holding none of the files the command
    writes (report.md, report.html, <panel>.png/.pdf/.nc) unless --force."""
    files = ["report.md", "report.html"]
    files += [f"{p}.{x}" for p in panels for x in ("png", "pdf", "nc")]
    output_folder(out, "--out", force, files, inputs=inputs)


@command()
@handles_errors
def reproduce(
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("pendula-reproduction"),
    only: Annotated[
        str | None, typer.Option(help="Comma-separated figures, e.g. fig2a,fig3c.")
    ] = None,
    quick: Annotated[
        bool,
        typer.Option(
            "--quick",
            help="Coarser grids and shorter simulations, PNGs only (about a third of the time).",
        ),
    ] = False,
    measured: Annotated[
        Path | None, typer.Option(help="Measured FRF to overlay on fig5c. " + MEASURED_FORMAT)
    ] = None,
    length: Annotated[float | None, typer.Option(help="Experiment link length, m.")] = None,
    joint_damping: Annotated[
        float | None,
        typer.Option(help="Experiment joint friction, N m s/rad [default: the model's, 1e-4]."),
    ] = None,
    drag: Annotated[
        float | None,
        typer.Option(help="Experiment air drag per bob, N s/m [default: the model's, 2e-5]."),
    ] = None,
    zeta: Annotated[
        float,
        typer.Option(help="Modal damping ratio instead of joints and drag (fills the gap)."),
    ] = 0.0,
    no_pdf: Annotated[bool, typer.Option("--no-pdf", help="PNG figures only.")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON.")] = False,
    force: ForceOpt = False,
) -> None:
    """Regenerate the paper's figures (2a-c, 3c-e, 4c-e, 5b-c) and Table 1 with a report.

    The report sets each of the paper's statements beside pendula's value and its pass
    criterion; rows that agree by construction (fitted) are not counted. Exit code 1 when a
    statement differs.
    """
    from ..core.errors import ParameterError
    from ..paper.experiment import ExperimentModel, load_measured_frf
    from ..paper.reproduce import FIGURES
    from ..paper.reproduce import reproduce as run

    names = None
    if only is not None:
        names = [s.strip() for s in only.split(",") if s.strip()]
        if not names:
            raise ParameterError("--only", f"names from {', '.join(FIGURES)}", only)
        unknown = [n for n in names if n not in FIGURES]
        if unknown:
            raise ParameterError("--only", f"names from {', '.join(FIGURES)}", ",".join(unknown))
    _out_dir(out, force, names or list(FIGURES), [measured])
    check_input(measured, "--measured")
    damp = _experiment_damping(joint_damping, drag, zeta)
    if length is not None:
        length = positive("--length", length)
    meas = load_measured_frf(measured) if measured is not None else None
    model = ExperimentModel(**damp) if length is None else ExperimentModel(length=length, **damp)
    total = len(names or FIGURES)
    from ._options import _interactive

    if as_json or not _interactive():
        summary = run(out, names, quick=quick, model=model, measured=meas, pdf=_pdf(no_pdf))
    else:
        from rich.console import Console
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        with Progress(
            TextColumn("{task.description}"),
            BarColumn(),
            TextColumn("{task.completed}/{task.total}"),
            TimeElapsedColumn(),
            transient=True,
            console=Console(stderr=True),
        ) as prog:
            task = prog.add_task("reproducing", total=total)

            def update(name: str, done: int, tot: int) -> None:
                prog.update(task, completed=done, description=f"reproducing {name}")

            summary = run(
                out,
                names,
                quick=quick,
                model=model,
                measured=meas,
                progress=update,
                pdf=_pdf(no_pdf),
            )
    if as_json:
        print_json(summary)
    else:
        con = out_console()
        marks = {
            "agrees": "[green]ok[/green]",
            "fitted": "[yellow]fitted[/yellow]",
            "DIFFERS": "[red]DIFFERS[/red]",
            "note": "[blue]note[/blue]",
        }
        for r in summary["rows"]:
            unit = f" {r['unit']}" if r["unit"] else ""
            crit = "" if r["status"] == "note" else f" ({r['criterion']})"
            con.print(
                f"{marks[r['status']]} {r['figure']}: {r['statement']}: paper "
                f"{fmt(r['paper'])}{unit}, pendula {fmt(r['computed'])}{unit}{crit}",
                markup=True,
            )
        con.print(summary["headline"])
        con.print(f"figures and report in {summary['out']}/ (report.md, report.html)")
    if summary["differ"]:
        raise typer.Exit(code=1)


def _experiment_damping(
    joint_damping: float | None, drag: float | None, zeta: float
) -> dict[str, Any]:
    """The damping options given, checked; the model's defaults for the others."""
    damp: dict[str, Any] = {"zeta": number("--zeta", zeta, low=0.0, high=1.0, high_open=True)}
    if joint_damping is not None:
        damp["joint_damping"] = number("--joint-damping", joint_damping, low=0.0)
    if drag is not None:
        damp["drag"] = number("--drag", drag, low=0.0)
    return damp


def _pdf(no_pdf: bool) -> bool | None:
    return False if no_pdf else None  # None: PDFs in the full run, none with --quick


@command()
@handles_errors
def experiment(
    length: Annotated[float | None, typer.Option(help="Link length, m.")] = None,
    mass: Annotated[float, typer.Option(help="Heavy mass, kg.")] = 0.1,
    joint_damping: Annotated[
        float | None,
        typer.Option(help="Joint friction, N m s/rad [default: the model's, 1e-4]."),
    ] = None,
    drag: Annotated[
        float | None, typer.Option(help="Air drag per bob, N s/m [default: the model's, 2e-5].")
    ] = None,
    zeta: Annotated[
        float,
        typer.Option(help="Modal damping ratio instead of joints and drag (fills the gap)."),
    ] = 0.0,
    measured: Annotated[
        Path | None, typer.Option(help="Measured FRF to overlay. " + MEASURED_FORMAT)
    ] = None,
    png: Annotated[Path, typer.Option(help="Figure to write (.png, .pdf, .svg).")] = Path(
        "experiment.png"
    ),
    force: ForceOpt = False,
) -> None:
    """The paper's experiment model: its gap in Hz and the FRF of the even masses.

    Prints the gap (large-payload bounds and the finite chain) and its dependence on the
    link length, and plots the transfer functions of masses 8-18 with measured data
    overlaid when given.
    """
    import numpy as np

    from ..core.atomic import save_figure
    from ..paper.experiment import ExperimentModel, load_measured_frf
    from ..paper.figures_experiment import experiment_panel

    check_input(measured, "--measured")
    check_outputs([("--png", png, FIGURE_SUFFIXES)], inputs=[measured], force=force)
    mass = positive("--mass", mass)
    damp = _experiment_damping(joint_damping, drag, zeta)
    if length is not None:
        length = positive("--length", length)
    meas = load_measured_frf(measured) if measured is not None else None
    model = ExperimentModel(mass=mass, **damp)
    if length is not None:
        model = ExperimentModel(mass=mass, length=length, **damp)
    gaps = model.gaps_hz()
    con = out_console()
    con.print(
        f"link length {model.length * 100:.3g} cm, heavy mass {model.mass:g} kg, "
        f"damping: {model.damping_label}"
    )
    con.print("large-payload gap: {:.2f} - {:.2f} Hz".format(*gaps["lattice"]))
    con.print("finite chain (rho = 16.6) gap: {:.2f} - {:.2f} Hz".format(*gaps["finite_chain"]))
    sens = model.sensitivity(model.length * np.array([0.5, 1.0, 2.0]), [model.mass])
    for ell, _, _, lo, hi in sens["length"]:
        con.print(f"  l = {ell * 100:.3g} cm: finite chain gap {lo:.2f} - {hi:.2f} Hz")
    panel = experiment_panel("experiment", model, meas)
    save_figure(panel.figure, png)
    con.print(f"wrote {png}")


def _analyze_api() -> dict[str, object]:
    from ..report.analyze import analyze as run

    return {k: api_default(run, k) for k in ("output", "masses", "input", "threshold_db")}


#: The API's defaults (``pendula.analyze``), so that the options default the same.
_API = _analyze_api()


@command()
@handles_errors
def analyze(
    chain_file: ChainArg,
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("pendula-analysis"),
    output: Annotated[
        str,
        typer.Option(help="What the FRF measures: angle, offset, position or acceleration."),
    ] = _API["output"],  # type: ignore[assignment]
    masses: MassesOpt = _API["masses"],  # type: ignore[assignment]
    input_: InputOpt = _API["input"],  # type: ignore[assignment]
    threshold_db: Annotated[
        float, typer.Option(help="Report bands isolated below this level (dB).")
    ] = _API["threshold_db"],  # type: ignore[assignment]
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON.")] = False,
    force: ForceOpt = False,
) -> None:
    """A report for your own chain: modes, gaps, lattice, FRF and isolation bands.

    Writes report.md, report.html, the figures and their data to --out.
    """
    from ..report.analyze import analyze as run

    _out_dir(out, force, ANALYZE_PANELS, [chain_file])
    threshold_db = finite("--threshold-db", threshold_db)
    chain = load(chain_file)
    summary = run(chain, out, threshold_db=threshold_db, output=output, masses=masses, input=input_)
    if as_json:
        print_json(summary)
        return
    con = out_console()
    for line in summary["lines"]:
        con.print(line)
    con.print(f"wrote {out}/report.md, report.html and figures")
