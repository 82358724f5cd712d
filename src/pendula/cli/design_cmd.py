"""CLI command ``design``: the chain that isolates a band under a spec's constraints."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from ..core.errors import ParameterError
from ._options import out_console, progress_bar
from ._util import ForceOpt, handles_errors, output_folder
from .app import command

__all__ = ["design", "DESIGN_FILES"]

#: The files ``design`` writes in its --out folder.
DESIGN_FILES = (
    "design.toml", "frf.png", "tolerance.png", "design.nc", "report.md", "report.html",
)  # fmt: skip


@command()
@handles_errors
def design(
    spec_file: Annotated[Path, typer.Argument(help="Design spec (TOML).")],
    out: Annotated[
        Path,
        typer.Option("--out", help="Folder for design.toml, frf.png, design.nc, report.md/.html."),
    ] = Path("pendula-design"),
    seed: Annotated[int, typer.Option("--seed", help="Seed of the perturbed starts.")] = 0,
    mass_tol: Annotated[
        str | None,
        typer.Option(
            "--mass-tol",
            help="Report: tolerance of every mass, 2% or 0.02 "
            "(default: the spec's [robust] mass_tol, else 2%).",
        ),
    ] = None,
    length_tol: Annotated[
        str | None,
        typer.Option(
            "--length-tol",
            help="Report: tolerance of every length "
            "(default: the spec's [robust] length_tol, else 1%).",
        ),
    ] = None,
    samples: Annotated[
        int, typer.Option("--samples", help="Report: Monte Carlo samples of the tolerances.")
    ] = 1000,
    budget: Annotated[
        float | None,
        typer.Option(
            "--budget",
            help="Seconds for the global search (default: a fixed number of evaluations).",
        ),
    ] = None,
    force: ForceOpt = False,
) -> None:
    """Design the chain that minimises the worst response over a band under a spec's
    constraints (links, each mass and length, total length and mass, damping, form).

    Writes the chain (design.toml), its FRF beside the single pendulum, the uniform chain and
    the best periodic chain (frf.png, design.nc), the Monte Carlo spread of the design under
    the parts' tolerances (tolerance.png), and report.md / report.html (the spec, the design
    table, the binding constraints, the comparison, the tolerance percentiles and, with the
    spec's required_db, the yield). When no chain found beats the single pendulum of the
    same hook height, the first line of the output and of the report says so. An
    infeasible spec (no chain within the bounds has a gap over the band) is an error naming
    the nearest achievable band.
    """
    from ..core import validate as v
    from ..core.atomic import save_figure
    from ..core.results import save_dataset
    from ..core.units import MEMORY_LIMIT_BYTES
    from ..design.analysis.tolerance import MAX_WORK as TOLERANCE_WORK
    from ..design.analysis.tolerance import check_tolerance, tolerance_analysis
    from ..design.optimize import design as run
    from ..design.spec import DesignSpec
    from ..plotting._common import use_headless_backend
    from ..report.writer import Panel, write_report
    from .tolerance_cmd import parse_fraction

    output_folder(out, "--out", force, DESIGN_FILES, inputs=[spec_file])
    spec = DesignSpec.from_file(spec_file)
    r = spec.robust
    mt = parse_fraction("--mass-tol", mass_tol) if mass_tol is not None else (
        r.mass_tol if r is not None else 0.02)  # fmt: skip
    lt = parse_fraction("--length-tol", length_tol) if length_tol is not None else (
        r.length_tol if r is not None else 0.01)  # fmt: skip
    dist = r.distribution if r is not None else "uniform"
    # the report's tolerance analysis runs after the design: its inputs are checked first
    check_tolerance("--mass-tol", mt, dist)
    check_tolerance("--length-tol", lt, dist)
    if isinstance(samples, bool) or samples < 1:
        raise ParameterError("--samples", "an integer >= 1", samples)
    seed = v.seed("--seed", seed)
    # the report's Monte Carlo, at the most links the spec allows (tolerance_analysis's bounds)
    n_top, points = spec.links[1], 200
    most = min(MEMORY_LIMIT_BYTES // (8 * (4 * n_top + 3 * points)),
               int(TOLERANCE_WORK // (n_top * points)))  # fmt: skip
    if samples > most:
        raise ParameterError(
            "--samples", f"at most {most} for up to {n_top} links (the report's Monte Carlo "
            f"keeps samples x (4 links + 3 x {points} frequencies) numbers, within "
            f"{MEMORY_LIMIT_BYTES / 1024**3:g} GiB, and computes samples x links x {points} "
            f"<= {TOLERANCE_WORK:.0e})", samples,
        )  # fmt: skip
    if budget is not None and not budget > 0:
        raise ParameterError("--budget", "a number of seconds > 0", budget)
    defaults = r is None and mass_tol is None and length_tol is None
    with progress_bar("designing", 1) as update:
        d = run(spec, seed=seed, progress=update, budget=budget)
    use_headless_backend()
    import matplotlib.pyplot as plt

    # every result is computed before the first file is written (a refusal writes nothing)
    tol = tolerance_analysis(
        d.chain, mt, lt, distribution=dist, samples=samples,
        band=spec.band if spec.unit != "Omega" else spec.band_rad_s,
        unit=spec.unit if spec.unit != "Omega" else "rad/s", seed=seed,
        damping=spec.damping_for(d.chain.n),
        threshold_db=spec.required_db,
    )  # fmt: skip
    out.mkdir(parents=True, exist_ok=True)
    d.save(out / "design.toml")
    fig = d.plot()
    save_figure(fig, out / "frf.png")
    plt.close(fig)
    tfig = tol.plot()
    save_figure(tfig, out / "tolerance.png")
    plt.close(tfig)
    save_dataset(d.to_xarray(), out / "design.nc")
    rows = ["| link | mass (kg) | length (m) |", "| --- | --- | --- |"]
    rows += [f"| {i} | {m:.5g} | {ell:.5g} |" for i, m, ell in d.table()]
    cons = ["| constraint | value | limit | holds | binds |", "| --- | --- | --- | --- | --- |"]
    cons += [
        f"| {c.name} | {c.value:.5g} {c.unit} | {c.limit:.5g} {c.unit} | "
        f"{'yes' if c.holds else 'NO'} | {'yes' if c.active else ''} |"
        for c in d.constraints
    ]
    comp = ["| chain | links | worst level (dB) | design adds (dB) |", "| --- | --- | --- | --- |"]
    refs = [d.single, d.uniform] + ([d.periodic] if d.periodic is not None else [])
    comp += [f"| design | {d.chain.n} | {d.worst_db:.2f} | |"]
    comp += [
        f"| {r.label} | {r.chain.n} | "
        + ("mode in band | |" if r.modes_in_band else
           f"{r.worst_db:.2f} | {r.worst_db - d.worst_db:.1f} |")
        for r in refs
    ]  # fmt: skip
    spec_text = spec.to_toml()  # a spec file: it can be pasted back
    panels = [
        Panel("spec", "the specification", text=spec_text),
        Panel("design", "the designed chain, from the cart down", text="\n".join(rows)),
        Panel(
            "frf",
            "response of the design and of the trivial answers",
            figure=fig,
            text="\n".join(comp),
        ),  # fmt: skip
        Panel(
            "constraints", "constraints (binding: at the limit within 0.1 %)", text="\n".join(cons)
        ),  # fmt: skip
        Panel(
            "tolerance",
            f"the parts' tolerances: {100 * mt:g} % on every mass, {100 * lt:g} % on every "
            f"length ({dist}, {samples} chains; payload acceleration)"
            + (
                " (the command's default tolerances: the spec has no [robust] table)"
                if defaults
                else ""
            ),
            figure=tfig,
            text="\n".join(_tolerance_rows(d, tol)),
        ),  # fmt: skip
    ]
    write_report(out, panels, f"pendula design: {spec.name or spec_file.name}", d.summary(),
                 notes_title="Summary", notes_first=True)  # fmt: skip
    con = out_console()
    for line in d.summary():
        con.print(line)
    con.print("wrote " + ", ".join(str(out / f) for f in DESIGN_FILES[:-1])
              + f" and {out / DESIGN_FILES[-1]}")  # fmt: skip


def _tolerance_rows(d: Any, tol: Any) -> list[str]:
    """The tolerance section's table: percentiles of the worst level (and the gap edges)."""
    pct = tol.percentiles((5.0, 50.0, 95.0))
    rows = ["| quantity | nominal | 5 % | median | 95 % |", "| --- | --- | --- | --- | --- |"]
    w = pct["worst_db"]
    rows.append(
        f"| worst level over the band (dB) | {tol.nominal_worst_db:.2f} | {w[5.0]:.2f} | "
        f"{w[50.0]:.2f} | {w[95.0]:.2f} |"
    )
    rows.append(f"| samples with a mode in the band | 0 | {int((tol.modes_in_band > 0).sum())} "
                f"of {tol.samples} | | |")  # fmt: skip
    if tol.threshold_db is not None:
        rows.append(f"\nyield (worst level at most required_db = {tol.threshold_db:g} dB): "
                    f"{100 * tol.yield_fraction:.1f} %")  # fmt: skip
    if d.spec.mass != "payload":
        rows.append("\n(the tolerance analysis follows the payload; the design's output is "
                    f"mass {d.spec.mass})")  # fmt: skip
    return rows
