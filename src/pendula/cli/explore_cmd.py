"""CLI command ``explore``: the browser explorer, served on this machine."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from ..core.errors import ParameterError
from ._options import ScaleOpt
from ._util import check_scale, handles_errors, load
from .app import command

__all__ = ["explore"]


@command()
@handles_errors
def explore(
    chain_file: Annotated[
        Path | None, typer.Argument(help="Chain file (TOML or JSON) to start from.")
    ] = None,
    port: Annotated[int, typer.Option(help="Port to serve on (0: any free port).")] = 0,
    no_browser: Annotated[
        bool, typer.Option("--no-browser", help="Do not open the page in a browser.")
    ] = False,
    scale: ScaleOpt = "auto",
) -> None:
    r"""Explore a chain in the browser: live band diagram, frequency response, poles, the
    deflected chain and a tone-burst animation, with controls for the chain, the damping and
    the band of interest. Prints the page's address (127.0.0.1) and serves until
    interrupted (Ctrl-C). Needs the explore extra: pip install "pendula\[explore]"."""
    if not 0 <= port <= 65535:
        raise ParameterError("--port", "a port number from 0 to 65535", port)
    scale_value = check_scale(scale)
    chain = load(chain_file) if chain_file is not None else None
    if chain is not None:
        from ..explore.state import require_point_chain

        require_point_chain(chain)
    from ..explore.server import serve  # it names the explore extra when that is missing

    def announce(url: str) -> None:
        print(f"pendula explore: serving {url} (Ctrl-C to stop)", flush=True)

    serve(chain, port=port, show=not no_browser, announce=announce, scale=scale_value)
    sys.stdout.flush()
