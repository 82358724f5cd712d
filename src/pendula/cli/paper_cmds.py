"""CLI commands ``reproduce`` (the paper), ``experiment`` and ``analyze`` (a user's chain)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ._util import (
    FIGURE,
    ForceOpt,
    check_outputs,
    console,
    handles_errors,
    input_file,
    load,
    names_list,
    number,
    output_folder,
    positive,
    print_json,
)
from .app import ChainArg, app

__all__ = ["reproduce", "experiment", "analyze"]


#: The figures (and data files) ``analyze`` writes besides report.md and report.html.
ANALYZE_PANELS = ("modes", "bands", "frf")


def _fmt(x: object) -> str:
    return x if isinstance(x, str) else format(float(x), ".4g")  # type: ignore[arg-type]


@app.command()
@handles_errors
def reproduce(
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("pendula-reproduction"),
    only: Annotated[
        str | None, typer.Option(help="Comma-separated figures, e.g. fig2a,fig3c.")
    ] = None,
    quick: Annotated[bool, typer.Option(help="Shorter simulations (under a minute).")] = False,
    measured: Annotated[
        Path | None, typer.Option(help="Measured FRF CSV to overlay on fig5c.")
    ] = None,
    length: Annotated[float | None, typer.Option(help="Experiment link length, m.")] = None,
    zeta: Annotated[float, typer.Option(help="Experiment modal damping ratio.")] = 0.03,
    no_pdf: Annotated[bool, typer.Option("--no-pdf", help="PNG figures only.")] = False,
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON.")] = False,
    force: ForceOpt = False,
) -> None:
    """Regenerate the paper's figures (2a-c, 3c-e, 4c-e, 5b-c) and Table 1 with a report."""
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from ..paper.experiment import ExperimentModel, load_measured_frf
    from ..paper.reproduce import FIGURES
    from ..paper.reproduce import reproduce as run

    names = names_list("--only", only, FIGURES)
    files = ["report.md", "report.html"]
    for n in names or FIGURES:
        files += [f"{n}.png", f"{n}.nc"] + ([] if no_pdf else [f"{n}.pdf"])
    output_folder(out, "--out", force, files, inputs=[measured])
    input_file(measured, "--measured", "CSV file")
    zeta = number("--zeta", zeta, low=0.0, high=1.0, high_open=True)
    if length is not None:
        length = positive("--length", length)
    model = (
        ExperimentModel(zeta=zeta) if length is None else ExperimentModel(length=length, zeta=zeta)
    )
    meas = load_measured_frf(measured) if measured is not None else None
    total = len(names or FIGURES)
    with Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total}"),
        TimeElapsedColumn(),
        transient=True,
        disable=as_json,
    ) as prog:
        task = prog.add_task("reproducing", total=total)

        def update(name: str, done: int, tot: int) -> None:
            prog.update(task, completed=done, description=f"reproducing {name}")

        summary = run(
            out, names, quick=quick, model=model, measured=meas, progress=update, pdf=not no_pdf
        )
    if as_json:
        print_json(summary)
        return
    con = console()
    for r in summary["rows"]:
        mark = {True: "[green]ok[/green]", False: "[red]DIFFERS[/red]", None: "[blue]note[/blue]"}[
            r["ok"]
        ]
        con.print(
            f"{mark} {r['figure']}: {r['statement']}: paper {r['paper']}, "
            f"pendula {_fmt(r['computed'])}"
        )
    con.print(
        f"{summary['agree']} of {summary['judged']} statements agree; "
        f"figures and report in {summary['out']}/ (report.md, report.html)"
    )
    if summary["agree"] != summary["judged"]:
        raise typer.Exit(code=1)


@app.command()
@handles_errors
def experiment(
    length: Annotated[float | None, typer.Option(help="Link length, m.")] = None,
    mass: Annotated[float, typer.Option(help="Heavy mass, kg.")] = 0.1,
    zeta: Annotated[float, typer.Option(help="Modal damping ratio.")] = 0.03,
    measured: Annotated[Path | None, typer.Option(help="Measured FRF CSV to overlay.")] = None,
    png: Annotated[Path, typer.Option(help="Figure to write.")] = Path("experiment.png"),
    force: ForceOpt = False,
) -> None:
    """The paper's experiment model: gap in Hz (lattice bounds and finite chain), its
    dependence on the link length, and the FRF of the even masses (measured data overlaid)."""
    import numpy as np

    from ..core.atomic import save_figure
    from ..paper.experiment import ExperimentModel, load_measured_frf
    from ..paper.figures_experiment import experiment_panel

    check_outputs({"--png": (png, FIGURE)}, force=force, inputs=[measured])
    input_file(measured, "--measured", "CSV file")
    mass = positive("--mass", mass)
    zeta = number("--zeta", zeta, low=0.0, high=1.0, high_open=True)
    if length is not None:
        length = positive("--length", length)
    model = ExperimentModel(mass=mass, zeta=zeta)
    if length is not None:
        model = ExperimentModel(mass=mass, zeta=zeta, length=length)
    meas = load_measured_frf(measured) if measured is not None else None
    gaps = model.gaps_hz()
    con = console()
    con.print(
        f"link length {model.length * 100:.3g} cm, heavy mass {model.mass:g} kg, "
        f"zeta {model.zeta:g}"
    )
    con.print("large-payload gap: {:.2f} - {:.2f} Hz".format(*gaps["lattice"]))
    con.print("finite chain (rho = 16.6) gap: {:.2f} - {:.2f} Hz".format(*gaps["finite_chain"]))
    sens = model.sensitivity(model.length * np.array([0.5, 1.0, 2.0]), [model.mass])
    for ell, _, _, lo, hi in sens["length"]:
        con.print(f"  l = {ell * 100:.3g} cm: finite chain gap {lo:.2f} - {hi:.2f} Hz")
    panel = experiment_panel("experiment", model, meas)
    save_figure(panel.figure, png)
    con.print(f"wrote {png}")


@app.command()
@handles_errors
def analyze(
    chain_file: ChainArg,
    out: Annotated[Path, typer.Option(help="Output folder.")] = Path("pendula-analysis"),
    as_json: Annotated[bool, typer.Option("--json", help="Print the summary as JSON.")] = False,
    force: ForceOpt = False,
) -> None:
    """A report for a user's chain: modes, gaps, equivalent lattice, FRF to the payload,
    isolation bands and the dispersion diagram."""
    from ..report.analyze import analyze as run

    files = ["report.md", "report.html"] + [
        f"{p}.{x}" for p in ANALYZE_PANELS for x in ("png", "nc")
    ]
    output_folder(out, "--out", force, files, inputs=[chain_file])
    chain = load(chain_file)
    summary = run(chain, out)
    if as_json:
        print_json(summary)
        return
    con = console()
    for line in summary["lines"]:
        con.print(line)
    con.print(f"wrote {out}/report.md, report.html and figures")
