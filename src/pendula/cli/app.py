"""The typer application and the ``modes`` command."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from .. import __version__
from ._options import FIGURE_SUFFIXES, check_outputs, out_console
from ._util import ForceOpt, handles_errors, load, print_json

__all__ = ["app", "main", "command", "unwrap_help"]


def _hide_flag_types() -> None:
    """typer's help shows a type column; for on/off flags (``--json``, ``--help``) it would
    read ``<bool>``, which takes no value. Show nothing there for flags."""
    from typer import core

    option = getattr(core, "TyperOption", None)
    original = getattr(option, "display_type_rich", None)
    if option is None or original is None or getattr(original, "_pendula", False):
        return

    def display_type_rich(self: Any, ctx: Any) -> Any:
        if getattr(self, "is_flag", False):
            return None
        return original(self, ctx)

    display_type_rich._pendula = True  # type: ignore[attr-defined]
    option.display_type_rich = display_type_rich


def _no_leading_blank_line() -> None:
    """typer pads the usage line of ``--help`` with a blank line above; keep the padding
    below and at the sides only, so that the help's first line is the usage."""
    from typer import rich_utils

    padding = getattr(rich_utils, "Padding", None)
    if padding is None or getattr(padding, "_pendula", False):
        return

    class _Padding(padding):  # type: ignore[misc, valid-type]
        _pendula = True

        def __init__(self, renderable: Any, pad: Any = (0, 0, 0, 0), **kw: Any) -> None:
            super().__init__(renderable, (0, 1, 1, 1) if pad == 1 else pad, **kw)

    rich_utils.Padding = _Padding  # type: ignore[misc]


_hide_flag_types()
_no_leading_blank_line()

app = typer.Typer(
    name="pendula",
    help="Dynamics, band gaps and isolation of chains of pendulums hanging from a cart.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def unwrap_help(doc: str | None) -> str:
    r"""A docstring as help text: paragraphs kept, the line breaks inside them removed (rich
    would otherwise print them as they are in the source, inside its boxes).

    >>> unwrap_help("First line.\n\n    Second paragraph\n    continues.\n    ")
    'First line.\n\nSecond paragraph continues.'
    """
    import inspect

    paragraphs = inspect.cleandoc(doc or "").split("\n\n")
    return "\n\n".join(" ".join(line.strip() for line in p.splitlines()) for p in paragraphs)


def command(**kwargs: Any) -> Any:
    """``app.command`` with the help text taken from the docstring, unwrapped."""

    def register(func: Any) -> Any:
        return app.command(help=unwrap_help(func.__doc__), **kwargs)(func)

    return register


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


@command()
@handles_errors
def modes(
    chain_file: ChainArg,
    k: Annotated[int | None, typer.Option("--k", help="Only the k lowest modes.")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Machine-readable output.")] = False,
    plot: Annotated[
        Path | None, typer.Option(help="Write the pole chart to this file (.png, .pdf, .svg).")
    ] = None,
    force: ForceOpt = False,
) -> None:
    """Natural frequencies of a chain in rad/s, Hz and Omega (modes numbered from 1)."""
    check_outputs([("--plot", plot, FIGURE_SUFFIXES)], inputs=[chain_file], force=force)
    chain = load(chain_file)
    m = chain.modes(k=k)
    if as_json:
        print_json(
            {
                "chain": chain.to_dict(),
                "omega0": chain.omega0,
                "modes": [
                    {"mode": int(i) + 1, "omega": float(w), "hz": float(h), "Omega": float(o)}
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
        out_console().print(table)
    if plot is not None:
        from ..core.atomic import save_figure

        save_figure(m.plot(), plot)


def _register() -> None:
    # Commands of other modules register themselves on import.
    from . import (  # noqa: F401
        analysis_cmds,
        bands_cmd,
        design_cmd,
        explore_cmd,
        move_cmd,
        nonlinear_cmd,
        paper_cmds,
        pareto_cmd,
        simulate_cmd,
        sweep_cmd,
        tolerance_cmd,
    )


def main() -> None:
    """Entry point of the ``pendula`` script."""
    _register()
    app()
