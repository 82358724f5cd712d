"""CLI command ``pareto``: designs of one spec at several budgets (mass or length)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from ..core.errors import ParameterError
from ._options import out_console, progress_bar
from ._util import ForceOpt, handles_errors, output_folder
from .app import command

__all__ = ["pareto", "PARETO_FILES"]

#: The files ``pareto`` writes in its --out folder.
PARETO_FILES = ("pareto.png", "pareto.nc", "report.md", "report.html")


@command()
@handles_errors
def pareto(
    spec_file: Annotated[Path, typer.Argument(help="Design spec (TOML).")],
    over: Annotated[
        str, typer.Option("--over", help="The budget traded: total_mass or total_length.")
    ] = "total_mass",
    points: Annotated[int, typer.Option("--points", help="Budgets, up to the spec's.")] = 5,
    out: Annotated[
        Path, typer.Option("--out", help="Folder for pareto.png, pareto.nc, report.md/.html.")
    ] = Path("pendula-pareto"),
    seed: Annotated[int, typer.Option("--seed", help="Seed of the perturbed starts.")] = 0,
    force: ForceOpt = False,
) -> None:
    """The trade-off of isolation against the total mass or the total length: one verified
    design per budget (from just above the lightest or shortest chain the spec allows up to
    its own limit), each beside the single pendulum of the same length and mass.
    """
    from ..core.atomic import save_figure
    from ..core.results import save_dataset
    from ..design.pareto import BUDGETS, pareto_front
    from ..design.spec import DesignSpec
    from ..plotting._common import use_headless_backend
    from ..report.writer import Panel, write_report

    if over not in BUDGETS:
        raise ParameterError("--over", "total_mass or total_length", over)
    if points < 2:
        raise ParameterError("--points", "an integer >= 2", points)
    output_folder(out, "--out", force, PARETO_FILES, inputs=[spec_file])
    spec = DesignSpec.from_file(spec_file)
    with progress_bar("designing", points) as update:
        front = pareto_front(spec, over=over, points=points, seed=seed, progress=update)
    use_headless_backend()
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig = front.plot()
    save_figure(fig, out / "pareto.png")
    plt.close(fig)
    save_dataset(front.to_xarray(), out / "pareto.nc")
    notes = [
        f"{int(sum(d is not None for d in front.designs))} of {front.values.size} budgets "
        "isolate the band",
    ]
    notes += [f"{front.values[i]:.4g} {front.unit}: {r}" for i, r in enumerate(front.reasons) if r]
    if front.dominated.any():
        notes.append("dominated points: a smaller budget did better (the optimiser's miss)")
    panels = [Panel("pareto", "worst level against the budget", figure=fig,
                    text="\n".join(front.table()))]  # fmt: skip
    write_report(out, panels, f"pendula pareto: {spec.name or spec_file.name}", notes,
                 notes_title="Summary", notes_first=True)  # fmt: skip
    con = out_console()
    for line in front.table():
        con.print(line)
    con.print("wrote " + ", ".join(str(out / f) for f in PARETO_FILES))
