"""Running a sweep on dask.distributed, chunk by chunk into its Zarr store, resumably.

Each task computes one chunk (a block of up to ``chunk_size`` chains, hundreds by default)
with the metrics' vectorised kernels and returns the values to the driver, which writes the
chunk into the store and then records it in the chunk log (:mod:`pendula.sweep.store`).
Workers need no access to the store. A re-run of the same sweep submits only the chunks the
log does not hold; a killed worker's tasks are recomputed by Dask (and never written twice:
only the driver writes, once per finished chunk); a killed driver loses at most the chunks
in flight. Every chain is computed from the spec alone (its coordinates and its seed), so a
chunk's values do not depend on which worker, run or order computed it: an interrupted and
resumed sweep gives, bit for bit, the store of an uninterrupted one.
"""

from __future__ import annotations

import logging
import os
import secrets
import shutil
import socket
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..core.errors import ParameterError
from ..core.extras import require_extra
from .metrics import ChainBatch, Metric, MetricContext, evaluate, get_metric
from .spec import SweepSpec, SweepSpecError, load_sweep
from .store import (
    DEFAULT_CHUNK,
    Blocks,
    Lock,
    StoreCheck,
    SweepStoreError,
    Writer,
    block_shape,
    check_not_locked,
    check_store,
    create_store,
    foreign_entries,
    is_store,
    open_store,
    remove_store,
    repair_log,
)

__all__ = [
    "run_sweep",
    "open_sweep",
    "SweepRun",
    "compute_chunk",
    "sweep_status",
    "verify_sweep",
    "local_cluster",
]

#: Tasks kept in flight per worker thread (the rest wait in the driver).
IN_FLIGHT = 4


def compute_chunk(
    spec: SweepSpec, blocks: Blocks, chunk: int, metrics: list[Metric]
) -> dict[str, Any]:
    """Every metric of the chains of ``chunk``, flat in C order (the task's body)."""
    nominal = []
    chains = []
    for point in blocks.points(chunk):
        p = spec.params_at(point)
        c = spec.nominal_at(p)
        nominal.append(c)
        chains.append(spec.disturbed(c, int(p["seed"])) if spec.disorder else c)
    batch = ChainBatch(chains, nominal, bool(spec.disorder))
    ctx = MetricContext(spec.metrics["unit"], spec.metrics["band"])
    return evaluate(metrics, batch, ctx)


def _limit_threads() -> None:
    """One compute thread per task on a worker (the worker's threads are the parallelism)."""
    from ..core._numba import load_numba

    nb = load_numba()
    if nb.get_num_threads() != 1:
        nb.set_num_threads(1)


def _task(spec: SweepSpec, blocks: Blocks, chunk: int, metrics: list[Metric]) -> dict[str, Any]:
    _limit_threads()
    return compute_chunk(spec, blocks, chunk, metrics)


@dataclass(frozen=True)
class SweepRun:
    """What :func:`run_sweep` did: the ``store``, its ``chunks`` in all, those ``computed``
    by this run and those found ``done`` before it, the wall time and the dashboard."""

    store: Path
    chunks: int
    computed: int
    skipped: int
    chains: int
    seconds: float
    dashboard: str | None
    workers: int

    @property
    def rate(self) -> float:
        """Chains per second of this run (computed chunks only)."""
        per = self.chains / self.chunks if self.chunks else 0.0
        return per * self.computed / self.seconds if self.seconds > 0 else float("nan")

    def to_xarray(self) -> Any:
        return open_sweep(self.store)

    def plot(self, x: str, y: str, var: str, ax: Any = None, **sel: Any) -> Any:
        from ..plotting.sweep import plot_sweep

        return plot_sweep(self.to_xarray(), x, y, var, ax=ax, **sel)


def verify_sweep(store: str | Path) -> StoreCheck:
    """Check a store on its own, by hashing (nothing is recomputed or written): every
    logged chunk against the size and checksum in its log line, the metadata and
    coordinates against the log's header. The result's ``intact``, ``complete``,
    ``damaged`` (chunk -> reason), ``missing`` and ``summary()`` (one line) say what was
    found; a folder that is not a sweep store raises :class:`SweepStoreError`."""
    return check_store(store)


def open_sweep(store: str | Path, verify: bool = True) -> Any:
    """The store as an ``xarray.Dataset`` (dimensions: the ``[vary]`` axes; variables: the
    metrics, with ``units``); chunks not yet computed are NaN (:func:`sweep_status`).

    With ``verify`` (the default) the store is checked first (:func:`verify_sweep`, by
    hashing) and a damaged one is refused with :class:`SweepStoreError` naming the bad
    chunks and their cells."""
    require_extra("sweep", "pendula sweep")
    import xarray as xr

    p = Path(store)
    if not is_store(p):
        raise SweepStoreError(f"{p} is not a pendula sweep store")
    if verify:
        check = check_store(p)
        if not check.intact:
            raise SweepStoreError(check.summary())
    try:
        return xr.open_zarr(p)
    except (ValueError, KeyError, OSError, TypeError) as exc:
        raise SweepStoreError(f"{p} cannot be opened ({' '.join(str(exc).split())[:200]})"
                              ) from None  # fmt: skip


def sweep_status(store: str | Path) -> dict[str, int]:
    """``{"chunks": total, "done": verified, "damaged": n, "missing": n}`` of a store."""
    require_extra("sweep", "pendula sweep")
    c = check_store(store)
    return {"chunks": c.blocks.count, "done": len(c.done) + len(c.unverified),
            "damaged": len(c.damaged), "missing": len(c.missing)}  # fmt: skip


def _dashboard_port() -> str:
    with socket.socket() as s:
        try:
            s.bind(("127.0.0.1", 8787))
        except OSError:
            return ":0"
    return ":8787"


def local_cluster(workers: int | None = None, dashboard: bool = True) -> Any:
    """The embedded default: a ``LocalCluster`` of ``workers`` processes (default: the
    machine's cores), one thread each, numba and BLAS on one thread, logs silenced, and
    every submitted task queued on the workers at once (``worker-saturation: inf``: a
    worker never waits for the driver between two tasks)."""
    import dask
    from distributed import LocalCluster

    n = workers or os.cpu_count() or 1
    with dask.config.set({"distributed.scheduler.worker-saturation": "inf"}):
        return LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            dashboard_address=_dashboard_port() if dashboard else ":0",
            silence_logs=logging.ERROR,
            env={"NUMBA_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"},
        )


def _client(scheduler: Any, workers: int | None, dashboard: bool) -> tuple[Any, Any, bool]:
    """``(client, cluster, owned)``: a LocalCluster of ``workers`` processes when
    ``scheduler`` is None, else a client of the given address (or the given Client)."""
    from distributed import Client

    # not made the default client: one that fails to connect would stay the default
    # and every later dask computation in this process would be sent to it
    if scheduler is None:
        cluster = local_cluster(workers, dashboard)
        return Client(cluster, set_as_default=False), cluster, True
    if isinstance(scheduler, str):
        try:
            return Client(scheduler, set_as_default=False), None, True
        except (OSError, ValueError, TypeError) as exc:
            raise ParameterError(
                "scheduler",
                "the address of a running Dask scheduler (tcp://host:8786)",
                scheduler,
                detail=" ".join(str(exc).split()),
            ) from None
    if hasattr(scheduler, "submit") and hasattr(scheduler, "scheduler_info"):
        return scheduler, None, False
    raise ParameterError("scheduler", "None, an address such as tcp://host:8786 or a Client",
                         scheduler)  # fmt: skip


def run_sweep(
    spec: SweepSpec | str | Path,
    store: str | Path,
    scheduler: Any = None,
    workers: int | None = None,
    chunk_size: int | None = None,
    overwrite: bool = False,
    progress: Callable[[int, int], None] | None = None,
    log: Callable[[str], None] | None = print,
    dashboard: bool = True,
) -> SweepRun:
    """Run (or resume) a sweep into the Zarr store ``store``.

    Parameters
    ----------
    spec : SweepSpec or path of a sweep file
    store : path
        The Zarr store (a folder). If it exists and holds this sweep, only the chunks its
        log does not hold are computed; if it holds another sweep it is refused unless
        ``overwrite``.
    scheduler : None, str, "inline" or distributed.Client
        None: a ``LocalCluster`` of ``workers`` processes (default: the machine's cores),
        one thread each. An address (``tcp://host:8786``): that cluster. A ``Client``: it.
        ``"inline"``: no Dask, every chunk in this process (small sweeps, debugging).
    workers : int, optional
        Worker processes of the local cluster.
    chunk_size : int, optional
        Chains per task and per Zarr chunk (default :data:`~pendula.sweep.store.DEFAULT_CHUNK`);
        a store keeps the chunks it was made with.
    overwrite : bool
        Replace a store of another sweep (or of another chunk size).
    progress : callable, optional
        ``progress(done, total)`` after each chunk written (chunks, those done before
        included).
    log : callable, optional
        Where the dashboard's address and notes are printed (``print``; None: silent).
    dashboard : bool
        Print the dashboard's address (the local cluster's is on port 8787 when free,
        else on a free port; with False on a free port, not printed).

    Returns
    -------
    SweepRun

    Examples
    --------
    >>> import tempfile, pathlib
    >>> spec = SweepSpec(base={"ratios": {"n": 15, "rho": 1e3}}, vary={"mu": [0.25, 0.5]},
    ...                  metrics={"names": ["gap_upper"]})
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "s.zarr"
    >>> r = run_sweep(spec, out, scheduler="inline", log=None)
    >>> [round(float(x), 4) for x in open_sweep(out).gap_upper]   # sqrt(2 / mu)
    [2.8284, 2.0]
    """
    require_extra("sweep", "pendula sweep")
    t0 = time.perf_counter()
    if not isinstance(spec, SweepSpec):
        spec = load_sweep(spec)
    if chunk_size is not None and (
        isinstance(chunk_size, bool) or not isinstance(chunk_size, int | np.integer)
        or chunk_size < 1
    ):  # fmt: skip
        raise ParameterError("chunk_size", "an integer >= 1", chunk_size)
    if workers is not None and (isinstance(workers, bool) or not 1 <= int(workers) <= 4096):
        raise ParameterError("workers", "an integer from 1 to 4096", workers)
    chunk = chunk_size or DEFAULT_CHUNK
    check_resources(spec, chunk if chunk_size is not None else None, store)
    metrics = [get_metric(n) for n in spec.metric_names]
    path = Path(store)
    say = log or (lambda s: None)
    inline = isinstance(scheduler, str) and scheduler == "inline"
    # every check before any write: the store (read only), then the scheduler
    empty = path.is_dir() and not path.is_symlink() and not any(path.iterdir())
    fresh = not path.exists() or empty  # an empty folder is taken as the store's place
    if not fresh:
        if overwrite:
            if is_store(path):
                check_not_locked(path)
                remove_store_check(path)
            elif not (path.is_dir() and not any(path.iterdir())):
                remove_store(path)  # raises: not a sweep store
        else:
            blocks = open_store(path, spec)
            if chunk_size is not None and blocks.block != block_shape(spec.shape, chunk_size):
                raise ParameterError(
                    "chunk_size", f"that of the store ({int(np.prod(blocks.block))} chains "
                    f"per chunk, blocks {blocks.block}) or overwrite", chunk_size,
                )  # fmt: skip
            check_not_locked(path)
            pre = _usable(check_store(path))
            if not pre.missing and not pre.damaged:
                if pre.bad_lines:  # garbled lines beside a whole log: dropped, nothing to do
                    fix = Lock(secrets.token_hex(6))
                    fix.acquire(path)
                    try:
                        repair_log(path)
                    finally:
                        fix.release()
                if progress is not None:
                    progress(blocks.count, blocks.count)
                return SweepRun(path, blocks.count, 0, blocks.count, spec.size,
                                time.perf_counter() - t0, None, 0)  # fmt: skip
    client = cluster = None
    owned = False
    if not inline:
        client, cluster, owned = _client(scheduler, workers, dashboard)
    run_id = secrets.token_hex(6)
    lock = Lock(run_id)
    writer: Writer | None = None
    try:
        if fresh or overwrite:
            if path.exists():
                if is_store(path):
                    lock.acquire(path)  # no other driver from here on
                    remove_store_check(path)
                    remove_store(path)
                else:
                    path.rmdir()  # the empty folder checked above (fails if no longer so)
            blocks = create_store(path, spec, chunk, lock)
            todo = list(range(blocks.count))
            damaged = []
        else:
            lock.acquire(path)
            repair_log(path)
            check = _usable(check_store(path))
            todo = sorted([*check.missing, *check.damaged])
            damaged = sorted(check.damaged)
            if check.damaged:
                say(f"recomputing {len(check.damaged)} damaged chunks of {path} (they "
                    f"failed verification: {', '.join(map(str, sorted(check.damaged)[:10]))}"
                    f"{' ...' if len(check.damaged) > 10 else ''})")  # fmt: skip
        skipped = blocks.count - len(todo)
        if skipped:
            say(f"resuming {path}: {skipped} of {blocks.count} chunks already done")
        writer = Writer(path, blocks, spec.metric_names)
        writer.discard(damaged)
        n_done = skipped
        if progress is not None:
            progress(n_done, blocks.count)

        def wrote(c: int, values: dict[str, Any]) -> None:
            nonlocal n_done
            assert writer is not None
            for _ in writer.write(c, values, run_id):
                n_done += 1
                if progress is not None:
                    progress(n_done, blocks.count)

        if inline or not todo:
            for c in todo:
                wrote(c, compute_chunk(spec, blocks, c, metrics))
            finish(writer, progress, n_done, blocks.count)
            return SweepRun(path, blocks.count, len(todo), skipped, spec.size,
                            time.perf_counter() - t0, None, 1 if todo else 0)  # fmt: skip
        from distributed import as_completed

        assert client is not None
        info = client.scheduler_info(n_workers=-1)
        has = "dashboard" in info.get("services", {})
        link = client.dashboard_link if has and (dashboard or not owned) else None
        nworkers = len(info["workers"])
        say(f"dask: {nworkers} workers; dashboard {link}" if link else f"dask: {nworkers} workers")
        spec_f = client.scatter(spec, broadcast=True)
        window = max(8, IN_FLIGHT * max(1, _threads(client)))
        pending = iter(todo)

        def submit(c: int) -> Any:
            key = f"pendula-sweep-{run_id}-{c}"
            return client.submit(_task, spec_f, blocks, c, metrics, key=key, pure=False)

        first = [submit(c) for _, c in zip(range(window), pending, strict=False)]
        futures = {f.key: c for f, c in zip(first, todo, strict=False)}
        ac = as_completed(first, with_results=True, loop=client.loop)
        for fut, values in ac:
            c = futures.pop(fut.key)
            wrote(c, values)
            nxt = next(pending, None)
            if nxt is not None:
                f2 = submit(nxt)
                futures[f2.key] = nxt
                ac.add(f2)
        finish(writer, progress, n_done, blocks.count)
        return SweepRun(path, blocks.count, len(todo), skipped, spec.size,
                        time.perf_counter() - t0, link, nworkers)  # fmt: skip
    finally:
        try:
            if writer is not None:
                writer.commit()  # the chunks written whole are logged, even on an error
        finally:
            lock.release()
            if owned and client is not None:
                client.close()
                if cluster is not None:
                    cluster.close()


def finish(writer: Writer, progress: Callable[[int, int], None] | None, n_done: int,
           total: int) -> None:  # fmt: skip
    """Commit the last written chunks and report them."""
    for _ in writer.commit():
        n_done += 1
        if progress is not None:
            progress(n_done, total)


def _usable(check: StoreCheck) -> StoreCheck:
    """The check of a store to add to: damaged metadata or log lines cannot be repaired."""
    if check.files:
        raise SweepStoreError(check.summary())
    return check


def remove_store_check(path: Path) -> None:
    """Refuse (before anything is removed) a store holding files that are not its own."""
    foreign = foreign_entries(path)
    if foreign:
        remove_store(path)  # raises, naming them


#: The store's size on disk per raw byte of metric values (measured: 10.5 of 32 bytes).
COMPRESSED = 1 / 3


def check_resources(spec: SweepSpec, chunk_size: int | None,
                    store: str | Path | None = None) -> None:  # fmt: skip
    """Refuse a sweep whose chunk count, driver or task memory would not fit (before
    anything is built or written; :func:`pendula.sweep.axes.check_chunks`), or whose new
    ``store`` would not fit on its disk (about a third of 8 bytes per chain and metric)."""
    from .axes import _gb, axis_sizes, check_chunks

    links = max(int(np.max(a.values)) for a in spec.axes if a.name == "n") if "n" in spec.dims \
        else spec.nominal.n  # fmt: skip
    # a chain object and the metrics' work arrays: about 1.5 kB and 200 bytes per link
    check_chunks(spec.vary, chunk_size or DEFAULT_CHUNK, len(spec.metric_names), spec.source,
                 chains_bytes=1536 + 200 * links)  # fmt: skip
    if store is None or Path(store).exists():
        return
    parent = Path(store).absolute().parent
    while not parent.exists() and parent != parent.parent:
        parent = parent.parent
    try:
        free = shutil.disk_usage(parent).free
    except OSError:
        return
    need = spec.size * len(spec.metric_names) * 8 * COMPRESSED
    if need > free:
        sizes = axis_sizes(spec.vary)
        big = max(sizes, key=lambda k: sizes[k][0])
        raise SweepSpecError(f"vary.{big}", f"fewer values: the store would take about "
                             f"{_gb(need)} on disk, {parent} has {_gb(free)} free",
                             sizes[big][0], spec.source)  # fmt: skip


def _threads(client: Any) -> int:
    try:
        info = client.scheduler_info(n_workers=-1)["workers"]
        return int(sum(w.get("nthreads", 1) for w in info.values()))
    except Exception:  # noqa: BLE001 - only sizes the window
        return 1
