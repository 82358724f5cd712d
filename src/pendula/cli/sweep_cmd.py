"""CLI commands ``sweep`` (``sweep run``) and ``sweep plot``: parameter studies on Dask."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated, Any

import typer
from typer.core import TyperGroup

from ..core.errors import ParameterError
from ._options import FIGURE_SUFFIXES, check_outputs, out_console
from ._util import ForceOpt, handles_errors
from .app import app, unwrap_help

__all__ = ["sweep_app", "run", "plot", "verify"]


class _RunByDefault(TyperGroup):
    """``pendula sweep SWEEP.toml ...`` means ``pendula sweep run SWEEP.toml ...``."""

    def parse_args(self, ctx: Any, args: list[str]) -> list[str]:
        if args and args[0] not in self.commands and not args[0].startswith("-"):
            args = ["run", *args]
        return super().parse_args(ctx, args)


sweep_app = typer.Typer(
    cls=_RunByDefault,
    no_args_is_help=True,
    help=unwrap_help(
        """Parameter studies of many chains on a Dask cluster, into a Zarr store.

        `pendula sweep SWEEP.toml --out STORE.zarr` (or `sweep run`) runs or resumes a
        sweep; `pendula sweep plot STORE.zarr --x mu --y rho --var gap_upper` draws a heat
        map; `pendula sweep verify STORE.zarr` checks a store's chunks against their
        checksums."""
    ),
)
app.add_typer(sweep_app, name="sweep")


def _progress_bar() -> Any:
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TaskProgressColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return Progress(
        TextColumn("chunks"),
        BarColumn(),
        MofNCompleteColumn(),
        TaskProgressColumn(),
        TextColumn("{task.fields[rate]}"),
        TimeElapsedColumn(),
        TextColumn("ETA"),
        TimeRemainingColumn(),
        console=Console(stderr=True),
        transient=False,
    )


@sweep_app.command(
    help=unwrap_help(
        """Run a sweep (or resume it: only the chunks not yet in the store are computed).

        With no --scheduler a LocalCluster of --workers processes (default: the machine's
        cores) runs it; with --scheduler tcp://host:8786 an existing Dask cluster does.
        The dashboard's address is printed; results go into the Zarr store chunk by chunk
        (xarray.open_zarr(STORE) opens it). A store of another sweep is refused unless
        --overwrite."""
    )
)
@handles_errors
def run(
    sweep_file: Annotated[Path, typer.Argument(help="Sweep file (TOML or JSON).")],
    out: Annotated[Path, typer.Option("--out", help="The Zarr store (a folder).")],
    scheduler: Annotated[
        str | None, typer.Option(help="Address of a Dask scheduler, e.g. tcp://host:8786.")
    ] = None,
    workers: Annotated[
        int | None, typer.Option(help="Worker processes of the local cluster.")
    ] = None,
    chunk_size: Annotated[
        int | None, typer.Option("--chunk-size", help="Chains per task (default 512).")
    ] = None,
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="Replace a store of another sweep.")
    ] = False,
    no_dashboard: Annotated[
        bool, typer.Option("--no-dashboard", help="Do not start the local dashboard.")
    ] = False,
) -> None:
    import time

    from ..sweep.run import check_resources, run_sweep
    from ..sweep.spec import load_sweep

    if workers is not None and not 1 <= workers <= 4096:
        raise ParameterError("--workers", "an integer from 1 to 4096", workers)
    if chunk_size is not None and chunk_size < 1:
        raise ParameterError("--chunk-size", "an integer >= 1", chunk_size)
    if out.resolve() == sweep_file.resolve():
        raise ParameterError("--out", "not the sweep file itself", str(out))
    spec = load_sweep(sweep_file)
    try:
        check_resources(spec, chunk_size, out)  # a sweep that would not fit: before any output
    except ParameterError as exc:
        if exc.name == "chunk_size":
            raise ParameterError("--chunk-size", str(exc).split(" must be ", 1)[1]) from None
        raise
    con = out_console()
    con.print(f"{spec.name or sweep_file.name}: {spec.size} chains over "
              f"{' x '.join(f'{d} ({k})' for d, k in zip(spec.dims, spec.shape, strict=True))}"
              f"; metrics {', '.join(spec.metric_names)}")  # fmt: skip
    bar = _progress_bar() if sys.stderr.isatty() else None
    state: dict[str, Any] = {}

    def progress(done: int, total: int) -> None:
        now = time.perf_counter()
        # the rate counts from the first chunk written (not from the cluster's start)
        if "t0" not in state or (done > state["d0"] and not state.get("started")):
            state.update(t0=now, d0=done, started="t0" in state)
        el = now - state["t0"]
        rate = (done - state["d0"]) / el if el > 0 else 0.0
        if bar is not None:
            if "task" not in state:
                state["task"] = bar.add_task("sweep", total=total, completed=done, rate="")
            bar.update(state["task"], completed=done, total=total, rate=f"{rate:.2f} chunks/s")

    if bar is not None:
        bar.start()
    try:
        res = run_sweep(spec, out, scheduler=scheduler, workers=workers, chunk_size=chunk_size,
                        overwrite=overwrite, progress=progress,
                        log=lambda text: con.print(text, markup=False),
                        dashboard=not no_dashboard)  # fmt: skip
    except ParameterError as exc:
        if exc.name in ("scheduler", "chunk_size"):  # the options' names, not the API's
            raise ParameterError(f"--{exc.name.replace('_', '-')}",
                                 str(exc).split(" must be ", 1)[1]) from None  # fmt: skip
        raise
    finally:
        if bar is not None:
            bar.stop()
    if res.computed:
        con.print(f"computed {res.computed} chunks ({res.skipped} done before) in "
                  f"{res.seconds:.1f} s, {res.rate:.4g} chains/s; wrote {out}")  # fmt: skip
    else:
        con.print(f"nothing to do: all {res.chunks} chunks of {out} are done")


@sweep_app.command(
    help="Heat map of one metric of a sweep store over two of its dimensions (or, without "
    "--y, the metric against one)."
)
@handles_errors
def plot(
    store: Annotated[Path, typer.Argument(help="The sweep's Zarr store.")],
    x: Annotated[str, typer.Option("--x", help="Dimension on the horizontal axis.")],
    var: Annotated[str, typer.Option("--var", help="The metric to show.")],
    y: Annotated[
        str | None,
        typer.Option(
            "--y",
            help="Dimension on the vertical axis (none: the metric against --x).",
        ),
    ] = None,
    select: Annotated[
        list[str] | None,
        typer.Option("--sel", help="DIM=VALUE for another dimension (nearest value)."),
    ] = None,
    reduce: Annotated[
        str, typer.Option(help="Over dimensions not selected: mean, min, max or median.")
    ] = "mean",
    png: Annotated[Path, typer.Option(help="Figure to write (.png, .pdf, .svg).")] = Path(
        "sweep.png"
    ),
    force: ForceOpt = False,
) -> None:
    from ..core.atomic import save_figure
    from ..plotting.sweep import plot_sweep
    from ..sweep.run import open_sweep

    check_outputs([("--png", png, FIGURE_SUFFIXES)], inputs=[], force=force)
    sel: dict[str, float] = {}
    for item in select or []:
        key, eq, val = item.partition("=")
        try:
            sel[key.strip()] = float(val)
        except ValueError:
            raise ParameterError("--sel", "DIM=VALUE with a number", item) from None
        if not eq:
            raise ParameterError("--sel", "DIM=VALUE", item)
    from ..sweep.run import verify_sweep
    from ..sweep.store import SweepStoreError

    check = verify_sweep(store)  # a damaged store is refused before anything is drawn
    if not check.intact:
        raise SweepStoreError(check.summary())
    ds = open_sweep(store, verify=False)
    fig = plot_sweep(ds, x, y, var, reduce=reduce, **sel)
    save_figure(fig, png)
    con = out_console()
    if check.missing:
        con.print(f"note: {check.summary()}; those cells are blank", markup=False)
    con.print(f"wrote {png}")


@sweep_app.command(
    help=unwrap_help(
        """Check a sweep store on its own, by hashing (nothing is recomputed or written):
        every logged chunk against the size and checksum in its log line, the metadata
        and coordinates against the log's header. Prints one line. Exit code 0: intact and
        complete; 1: intact, chunks still missing (run the sweep again to finish it); 2:
        damaged (the chunks and cells named; running the sweep again recomputes damaged
        chunks) or not a sweep store."""
    )
)
@handles_errors
def verify(store: Annotated[Path, typer.Argument(help="The sweep's Zarr store.")]) -> None:
    from ..sweep.run import verify_sweep

    check = verify_sweep(store)
    if not check.intact:
        from ._util import fail

        fail(check.summary())
    out_console().print(check.summary(), markup=False)
    if check.missing:
        raise typer.Exit(code=1)
