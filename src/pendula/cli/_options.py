"""Options and checks shared by several CLI commands (internal).

The option names and defaults follow the API: ``--output`` is what is measured (the API's
``output=``: angle, offset, position, acceleration), ``--masses`` which masses (the API's
``masses=``: payload, all, or numbers), ``--input`` what drives (``input=``); defaults are
read from the API functions' signatures, so that both stay the same.
"""

from __future__ import annotations

import inspect
import os
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any

import typer

from ..core.errors import ParameterError
from ..model.damping import Damping
from ._util import check_outputs  # the output policy, in one place

__all__ = [
    "JointOpt",
    "DragOpt",
    "AlphaOpt",
    "BetaOpt",
    "ZetaOpt",
    "MassesOpt",
    "InputOpt",
    "FIGURE_SUFFIXES",
    "DATA_SUFFIXES",
    "ANIMATION_SUFFIXES",
    "api_default",
    "make_damping",
    "parse_drag",
    "check_input",
    "check_outputs",
    "out_console",
    "progress_bar",
    "require_drag_support",
]

FIGURE_SUFFIXES = (".png", ".pdf", ".svg", ".eps", ".ps", ".jpg", ".jpeg", ".tif", ".tiff")
DATA_SUFFIXES = (".nc", ".csv")
ANIMATION_SUFFIXES = (".gif", ".mp4")


def api_default(func: Callable[..., Any], name: str) -> Any:
    """The default of parameter ``name`` of the API function ``func``."""
    return inspect.signature(func).parameters[name].default


JointOpt = Annotated[
    float, typer.Option("--joint-damping", help="Rotational damper at every joint, N m s/rad.")
]
DragOpt = Annotated[
    str,
    typer.Option(
        "--drag",
        help="Viscous drag on each mass's absolute horizontal velocity (air drag, dampers to "
        "the ground), N s/m: one value for every mass or a comma list from the top.",
    ),
]
AlphaOpt = Annotated[float, typer.Option("--alpha", help="Rayleigh mass coefficient, 1/s.")]
BetaOpt = Annotated[float, typer.Option("--beta", help="Rayleigh stiffness coefficient, s.")]
ZetaOpt = Annotated[float, typer.Option("--zeta", help="Modal damping ratio (alone).")]
MassesOpt = Annotated[
    str,
    typer.Option(
        "--masses", help="Which masses: 'payload', 'all' or numbers such as '8,10,12' (1 = top)."
    ),
]
ScaleOpt = Annotated[
    str,
    typer.Option(
        "--scale",
        help="Exaggeration of the animated motion: 'auto' (the largest displacement a tenth "
        "of the chain's length, the factor printed on the frame) or a number (1 = true scale).",
    ),
]
InputOpt = Annotated[
    str, typer.Option("--input", help="Per unit cart 'displacement' or 'acceleration'.")
]


def parse_drag(text: str) -> float | list[float]:
    """``"0.02"`` -> 0.02, ``"0.1,0.2"`` -> [0.1, 0.2] (N s/m).

    >>> parse_drag("0.02"), parse_drag("0.1, 0.2")
    (0.02, [0.1, 0.2])
    """
    parts = [p.strip() for p in str(text).split(",")]
    allowed = "a number or a comma list of numbers (N s/m)"
    try:
        values = [float(p) for p in parts if p]
    except ValueError:
        raise ParameterError("--drag", allowed, text) from None
    if not values:
        raise ParameterError("--drag", allowed, text)
    return values[0] if len(values) == 1 and "," not in str(text) else values


def make_damping(
    joint: float, alpha: float, beta: float, zeta: float, drag: str | float = 0.0
) -> Damping:
    """The :class:`Damping` of the damping options."""
    import numpy as np

    c = parse_drag(drag) if isinstance(drag, str) else drag
    values = float(c) if isinstance(c, float) else np.asarray(c, dtype=float)
    return Damping(joints=joint, drag=values, alpha=alpha, beta=beta, zeta=zeta)


def check_input(path: Path | None, option: str) -> None:
    """Refuse a missing or unreadable input file before any work."""
    if path is None:
        return
    p = Path(path)
    if not p.is_file():
        raise ParameterError(option, "an existing file", str(p))
    if not os.access(p, os.R_OK):
        raise ParameterError(option, "a readable file", str(p))


def out_console() -> Any:
    """A console for results: long lines are not hard-wrapped when piped, no colouring of
    numbers."""
    from rich.console import Console

    return Console(soft_wrap=True, highlight=False)


def _interactive() -> bool:
    return sys.stderr.isatty()


@contextmanager
def progress_bar(description: str, total: int, enabled: bool = True) -> Iterator[Any]:
    """A rich progress bar on stderr (only on a terminal); yields ``update(done, total)``."""
    if not (enabled and _interactive()):
        yield lambda done, tot: None
        return
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    with Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total}"),
        TimeRemainingColumn(),
        transient=True,
        console=Console(stderr=True),
    ) as prog:
        task = prog.add_task(description, total=total)

        def update(done: int, tot: int) -> None:
            prog.update(task, completed=done, total=tot)

        yield update


def require_drag_support(damping: Damping, analysis: str) -> None:
    """Refuse ``--drag`` where the analysis does not use it yet (a probe on a one-link
    chain: drag must change the response), instead of silently ignoring it."""
    if not damping.has_drag:
        return
    import numpy as np

    from ..model.chain import Chain

    c = Chain.uniform(1, mass=1.0, length=1.0)
    d = Damping(drag=1.0)
    a: Any
    b: Any
    if analysis == "frf":
        a = c.frequency_response([2.0], output="offset", damping=d).response
        b = c.frequency_response([2.0], output="offset").response
    else:
        from ..time.excitations import Harmonic

        t = np.linspace(0.0, 1.0, 21)
        exc = Harmonic(frequency=1.0, amplitude=1e-2)
        a = c.simulate(t, exc, damping=d).angles
        b = c.simulate(t, exc).angles
    if np.allclose(a, b, rtol=1e-12, atol=0.0):
        raise ParameterError(
            "--drag",
            f"0 (drag damping is not supported by {analysis} yet)",
            ",".join(f"{x:g}" for x in damping.drag_values),
        )
