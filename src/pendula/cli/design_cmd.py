"""CLI command ``design``: the chain that isolates a band under a spec's constraints."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ._options import out_console, progress_bar
from ._util import ForceOpt, handles_errors, output_folder
from .app import command

__all__ = ["design", "DESIGN_FILES"]

#: The files ``design`` writes in its --out folder.
DESIGN_FILES = ("design.toml", "frf.png", "design.nc", "report.md", "report.html")


@command()
@handles_errors
def design(
    spec_file: Annotated[Path, typer.Argument(help="Design spec (TOML).")],
    out: Annotated[
        Path,
        typer.Option("--out", help="Folder for design.toml, frf.png, design.nc, report.md/.html."),
    ] = Path("pendula-design"),
    seed: Annotated[int, typer.Option("--seed", help="Seed of the perturbed starts.")] = 0,
    force: ForceOpt = False,
) -> None:
    """Design the chain that minimises the worst response over a band under a spec's
    constraints (links, each mass and length, total length and mass, damping, form).

    Writes the chain (design.toml), its FRF beside the single pendulum, the uniform chain and
    the best periodic chain (frf.png, design.nc), and report.md / report.html (the spec, the
    design table, the binding constraints, the comparison). An infeasible spec (no chain
    within the bounds has a gap over the band) is an error naming the nearest achievable
    band.
    """
    from ..core.atomic import save_figure
    from ..core.results import save_dataset
    from ..design.optimize import design as run
    from ..design.spec import DesignSpec
    from ..plotting._common import use_headless_backend
    from ..report.writer import Panel, write_report

    output_folder(out, "--out", force, DESIGN_FILES, inputs=[spec_file])
    spec = DesignSpec.from_file(spec_file)
    with progress_bar("designing", 1) as update:
        d = run(spec, seed=seed, progress=update)
    use_headless_backend()
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    d.save(out / "design.toml")
    fig = d.plot()
    save_figure(fig, out / "frf.png")
    plt.close(fig)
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
        f"| {r.label} | {r.chain.n} | {r.worst_db:.2f} | {r.worst_db - d.worst_db:.1f} |"
        for r in refs
    ]
    spec_text = "\n".join(f"{k} = {v}" for k, v in spec.to_dict().items())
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
    ]
    write_report(out, panels, f"pendula design: {spec.name or spec_file.name}", d.summary(),
                 notes_title="Summary", notes_first=True)  # fmt: skip
    con = out_console()
    for line in d.summary():
        con.print(line)
    con.print(f"wrote {out / 'design.toml'}, {out / 'frf.png'}, {out / 'design.nc'}, "
              f"{out / 'report.md'} and {out / 'report.html'}")  # fmt: skip
