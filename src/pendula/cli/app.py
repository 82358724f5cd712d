"""The typer application and the ``modes`` command."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from .. import __version__
from ._util import FIGURE, ForceOpt, check_outputs, console, handles_errors, load, print_json

__all__ = ["app", "main"]

app = typer.Typer(
    name="pendula",
    help="Dynamics, band gaps and isolation of chains of pendulums hanging from a cart.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

ChainArg = Annotated[Path, typer.Argument(help="Chain file (TOML or JSON).")]


def _version(value: bool) -> None:
    if value:
        print(f"pendula {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Print the version.")
    ] = False,
) -> None:
    """pendula: chains of pendulums, their modes, responses and band gaps."""


@app.command()
@handles_errors
def modes(
    chain_file: ChainArg,
    k: Annotated[int | None, typer.Option("--k", help="Only the k lowest modes.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Machine-readable output.")] = False,
    plot: Annotated[Path | None, typer.Option(help="Write the pole chart to this PNG.")] = None,
    force: ForceOpt = False,
) -> None:
    """Natural frequencies of a chain in rad/s, Hz and Omega."""
    check_outputs({"--plot": (plot, FIGURE)}, force=force, inputs=[chain_file])
    chain = load(chain_file)
    m = chain.modes(k=k)
    if as_json:
        print_json(
            {
                "chain": chain.to_dict(),
                "omega0": chain.omega0,
                "modes": [
                    {"index": int(i), "omega": float(w), "hz": float(h), "Omega": float(o)}
                    for i, w, h, o in zip(m.index, m.omega, m.hz, m.Omega, strict=True)
                ],
            }
        )
    else:
        from rich.table import Table

        table = Table(
            title=chain.name or f"chain of {chain.n} links",
            caption=f"omega0 = {chain.omega0:.6g} rad/s; Omega = omega / omega0",
        )
        for col in ("mode", "omega (rad/s)", "f (Hz)", "Omega"):
            table.add_column(col, justify="right")
        for i, w, h, o in zip(m.index, m.omega, m.hz, m.Omega, strict=True):
            table.add_row(str(i + 1), f"{w:.6g}", f"{h:.6g}", f"{o:.6g}")
        console().print(table)
    if plot is not None:
        from ..core.atomic import save_figure

        save_figure(m.plot(), plot)


def _register() -> None:
    # Commands of other modules register themselves on import.
    from . import analysis_cmds, bands_cmd, paper_cmds, simulate_cmd  # noqa: F401


def main() -> None:
    """Entry point of the ``pendula`` script."""
    _register()
    app()
