"""Options shared by several CLI commands (internal)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Annotated, Any

import typer

from ..model.damping import Damping

__all__ = ["JointOpt", "AlphaOpt", "BetaOpt", "ZetaOpt", "make_damping", "progress_bar"]

JointOpt = Annotated[
    float, typer.Option("--joint-damping", help="Rotational damper at every joint, N m s/rad.")
]
AlphaOpt = Annotated[float, typer.Option("--alpha", help="Rayleigh mass coefficient, 1/s.")]
BetaOpt = Annotated[float, typer.Option("--beta", help="Rayleigh stiffness coefficient, s.")]
ZetaOpt = Annotated[float, typer.Option("--zeta", help="Modal damping ratio (alone).")]


def make_damping(joint: float, alpha: float, beta: float, zeta: float) -> Damping:
    return Damping(joints=joint, alpha=alpha, beta=beta, zeta=zeta)


@contextmanager
def progress_bar(description: str, total: int, enabled: bool = True) -> Iterator[Any]:
    """A rich progress bar; yields ``update(done, total)``."""
    if not enabled:
        yield lambda done, tot: None
        return
    from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

    with Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total}"),
        TimeRemainingColumn(),
        transient=True,
    ) as prog:
        task = prog.add_task(description, total=total)

        def update(done: int, tot: int) -> None:
            prog.update(task, completed=done, total=tot)

        yield update
